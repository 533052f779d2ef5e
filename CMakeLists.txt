cmake_minimum_required(VERSION 3.25)
project(guidedrl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(Torch REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Catch2 2.13 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
# The hand-written network passes call BLAS directly: the generic libblas.so, which Debian's
# alternatives point at the same OpenBLAS LibTorch uses (scripts/setup.sh sets them).
set(BLA_VENDOR Generic)
find_package(BLAS REQUIRED)

# One library per top-level folder keeps the dependency direction explicit:
#   core  <-  envs, policies;  policies  <-  algorithms;  envs, algorithms  <-  experiments
# (scripts/check_layering.sh, the `layering` test, holds the includes to it).
# They are object libraries: components register themselves by name from static initialisers,
# and an executable that links the objects directly keeps every registration.
function(guidedrl_library name folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(${name} OBJECT ${sources})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

set(GUIDEDRL_GENERATED ${CMAKE_BINARY_DIR}/generated)

guidedrl_library(guidedrl_core core)
# The built-in structures are compiled in (core/builtin_structures.h), so that a run reads no data
# file of the installation; editing one of them reconfigures the build.
file(GLOB structure_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/structures/*.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${structure_files})
set(structure_entries "")
foreach(structure_file ${structure_files})
  get_filename_component(structure_name ${structure_file} NAME_WE)
  file(READ ${structure_file} structure_text)
  string(APPEND structure_entries
         "      {\"${structure_name}\", R\"guidedrl(${structure_text})guidedrl\"},\n")
endforeach()
file(CONFIGURE OUTPUT ${GUIDEDRL_GENERATED}/builtin_structure_files.cpp CONTENT
     "#include \"core/builtin_structures.h\"\n\nnamespace guidedrl {\n\n\
const std::map<std::string, const char*>& builtin_structure_files() {\n\
  static const std::map<std::string, const char*> files = {\n@structure_entries@  };\n\
  return files;\n}\n\n}  // namespace guidedrl\n" @ONLY)
target_sources(guidedrl_core PRIVATE ${GUIDEDRL_GENERATED}/builtin_structure_files.cpp)
target_link_libraries(guidedrl_core PUBLIC ${TORCH_LIBRARIES} Eigen3::Eigen nlohmann_json::nlohmann_json
                                           spdlog::spdlog fmt::fmt Threads::Threads)

guidedrl_library(guidedrl_policies policies)
# GCC vectorises the activation selects only when it may assume that float operations do not
# trap; the values computed are the same.
set_source_files_properties(policies/fused/kernels/dense_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)
# at::parallel_for splits the AVX-512 and AVX2 products over `guidedrl --threads` only where they
# are compiled with OpenMP, LibTorch's own thread pool (libgomp). GCC 12's AVX-512 shuffle
# intrinsics warn about their own undefined pass-through operand (GCC bug 105593). The epilogues
# must round as the separate loops do, which GCC's default contraction of a * b + c into an FMA
# would not.
set(product_options "${OpenMP_CXX_FLAGS};-Wno-maybe-uninitialized;-ffp-contract=off")
set_source_files_properties(policies/fused/kernels/avx512_gemm.cpp PROPERTIES COMPILE_OPTIONS
                            "${product_options}")
# Every loop of the AVX2 product starts on a 64-byte line, so that its tile's inner loop (about
# 120 bytes) does: where GCC happened to place it, the same loop measured up to 9 % slower in
# some builds (Zen 3; the AVX-512 kernel was not measured).
set_source_files_properties(policies/fused/kernels/avx2_gemm.cpp PROPERTIES COMPILE_OPTIONS
                            "${product_options};-falign-loops=64")
set_source_files_properties(policies/fused/kernels/avx512_rows.cpp
                            policies/fused/kernels/avx512_narrow_gemm.cpp
                            policies/fused/kernels/avx2_rows.cpp
                            policies/fused/kernels/avx2_narrow_gemm.cpp
                            PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-ffp-contract=off")
# Adam's square root vectorises only when it need not set errno (its argument is never negative).
# Its AVX clones must not contract a * b + c into one rounding that the tensor arithmetic it
# reproduces does not have (GCC contracts by default in C++); its explicit std::fma stays.
set_source_files_properties(policies/optim/flat_adam.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-ffp-contract=off")
target_link_libraries(guidedrl_policies PUBLIC guidedrl_core BLAS::BLAS OpenMP::OpenMP_CXX)
guidedrl_library(guidedrl_envs envs)
target_link_libraries(guidedrl_envs PUBLIC guidedrl_core)
guidedrl_library(guidedrl_algorithms algorithms)
target_link_libraries(guidedrl_algorithms PUBLIC guidedrl_policies)
guidedrl_library(guidedrl_experiments experiments)
target_link_libraries(guidedrl_experiments PUBLIC guidedrl_envs guidedrl_policies
                                                   guidedrl_algorithms CLI11::CLI11)
target_compile_definitions(guidedrl_experiments PRIVATE GUIDEDRL_VERSION="${PROJECT_VERSION}")
# The revision that run directories record is read at every build, not once at configure time:
# a binary rebuilt after a commit must not report the commit it was configured at.
add_custom_target(guidedrl_git_revision
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                          -DOUTPUT=${GUIDEDRL_GENERATED}/guidedrl_git_revision.h
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/git_revision.cmake
                  BYPRODUCTS ${GUIDEDRL_GENERATED}/guidedrl_git_revision.h VERBATIM)
add_dependencies(guidedrl_experiments guidedrl_git_revision)
target_include_directories(guidedrl_experiments PRIVATE ${GUIDEDRL_GENERATED})

# Links the objects of every component library, so that all name registrations are kept.
function(guidedrl_link_components target)
  target_link_libraries(${target} PRIVATE guidedrl_core guidedrl_policies guidedrl_envs
                                          guidedrl_algorithms guidedrl_experiments)
endfunction()

add_executable(guidedrl experiments/main.cpp)
guidedrl_link_components(guidedrl)
set_target_properties(guidedrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
add_subdirectory(tests)
