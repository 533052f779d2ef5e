include(Catch)

# Catch2's main is compiled once and shared by every test binary.
add_library(guidedrl_test_main STATIC test_main.cpp)
target_link_libraries(guidedrl_test_main PUBLIC Catch2::Catch2)

# One binary per tests/*_test.cpp, each test case a ctest test. Tests that read ../shared find
# it through GUIDEDRL_SHARED_DIR and skip with a message when it is absent.
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${test_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  guidedrl_link_components(${name})
  target_link_libraries(${name} PRIVATE guidedrl_test_main)
  target_compile_definitions(${name} PRIVATE
    GUIDEDRL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GUIDEDRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GUIDEDRL_BINARY="$<TARGET_FILE:guidedrl>")
  add_dependencies(${name} guidedrl)
  # The fuzz battery also runs alone: `ctest -L fuzz`.
  if(name STREQUAL "fuzz_test")
    catch_discover_tests(${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  else()
    catch_discover_tests(${name} PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# The hand-written passes and agents once more on OpenBLAS (GUIDEDRL_GEMM=blas), the product of
# CPUs without AVX2, and on the AVX2 kernel (GUIDEDRL_GEMM=avx2), which CPUs with AVX-512 would
# not otherwise run; the products' tests also on AVX2, for its fused epilogues. `--name` only gives
# each further discovery its own file.
foreach(name network_pass_test agent_reference_test)
  catch_discover_tests(${name} TEST_PREFIX "openblas: " EXTRA_ARGS --name openblas
                       PROPERTIES TIMEOUT 300 ENVIRONMENT GUIDEDRL_GEMM=blas)
endforeach()
# Only where the configuring machine has AVX2 and FMA (elsewhere GUIDEDRL_GEMM=avx2 is refused).
set(cpu_flags "")
if(EXISTS /proc/cpuinfo)
  file(STRINGS /proc/cpuinfo cpu_flags REGEX "^flags" LIMIT_COUNT 1)
endif()
if(cpu_flags MATCHES " avx2( |$)" AND cpu_flags MATCHES " fma( |$)")
  foreach(name gemm_test network_pass_test agent_reference_test)
    catch_discover_tests(${name} TEST_PREFIX "avx2: " EXTRA_ARGS --name avx2
                         PROPERTIES TIMEOUT 300 ENVIRONMENT GUIDEDRL_GEMM=avx2)
  endforeach()
endif()

# Opt-in: `guidedrl sweep --executor slurm --submit` on a throwaway single-node Slurm
# (scripts/slurm_local.sh; GUIDEDRL_SLURM=1 scripts/setup.sh installs it). Skips without slurmctld.
# scripts/test.sh excludes it (-LE slurm); run it with `ctest --test-dir build -L slurm`.
add_test(NAME slurm_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:guidedrl>)
set_tests_properties(slurm_sweep PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 400)

# The include direction of the top-level folders (scripts/check_layering.sh): one line per
# offending include.
add_test(NAME layering
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_layering.sh ${PROJECT_SOURCE_DIR})
