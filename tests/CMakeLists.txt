# tests/: one folder per concern, each with its own CMakeLists.txt using fastrack_test().
set(FASTRACK_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "The shared/ folder (spec, data)")

# fastrack_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [PROPERTIES key value ...])
# PROPERTIES are ctest properties for every test the executable holds.
function(fastrack_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE fastrack_build_flags ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FASTRACK_SHARED_DIR="${FASTRACK_SHARED_DIR}"
    FASTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    FASTRACK_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 ${ARG_PROPERTIES})
endfunction()

# The counting operator new of the allocation tests (tests/support): a source for their own
# executables, since replacing operator new is per program.
set(FASTRACK_COUNTING_ALLOCATOR ${CMAKE_CURRENT_SOURCE_DIR}/support/src/counting_allocator.cpp)

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
