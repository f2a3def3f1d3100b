# One Catch2 (v2) test binary per library, every case registered with ctest.
# Listing the cases runs each binary once after linking it; a tree whose binaries cannot run on
# the build machine (scripts/cuda_prebuild.sh: CUDA libraries only on the GPU machine) turns that
# off and registers each binary as one test.
option(MDQN_TEST_DISCOVERY "register each Catch2 case with ctest (runs every test binary after linking it)" ON)
add_library(mdqn_test_main STATIC support/catch_main.cpp)
target_link_libraries(mdqn_test_main PUBLIC Catch2::Catch2)
target_include_directories(mdqn_test_main PUBLIC ${PROJECT_SOURCE_DIR})

# mdqn_add_test_binary(<name> <library> SOURCES ...): builds <name>, links the library under test.
function(mdqn_add_test_binary name lib)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mdqn_test_main ${lib})
  target_compile_definitions(${name} PRIVATE MDQN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  mdqn_set_warnings(${name})
  if(MDQN_TEST_DISCOVERY)
    catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} PROPERTIES TIMEOUT 600)
  else()
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endif()
endfunction()

# Each library's tests live in tests/<lib>/ (mirroring the source tree).
foreach(lib util config core models replay envs experiments)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()

# c10's logging CHECK must not replace Catch's in any test source (tests/support/catch_torch.h).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME catch_macros COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/support/check_catch_macros.py
                                   ${PROJECT_BINARY_DIR}/compile_commands.json)
set_tests_properties(catch_macros PROPERTIES TIMEOUT 600)
