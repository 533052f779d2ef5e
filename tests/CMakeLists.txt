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
  catch_discover_tests(${name} PROPERTIES TIMEOUT 300)
endforeach()
