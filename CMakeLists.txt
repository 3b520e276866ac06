cmake_minimum_required(VERSION 3.25)
project(fastrack VERSION 0.1.0 LANGUAGES CXX)

# One place for the language level and the warning policy; every target links
# fastrack_build_flags so the test build (FASTRACK_WERROR=ON) fails on a warning.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FASTRACK_WERROR "Treat warnings as errors" OFF)
option(FASTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FASTRACK_TESTS "Build the GoogleTest suites" ON)
option(FASTRACK_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FASTRACK_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(cmake/BuildFlags.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# Layers, in dependency order (architecture.md, "Layout").
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(fusion)
add_subdirectory(drivers)
add_subdirectory(interlock)
add_subdirectory(controller)
add_subdirectory(tools)

if(FASTRACK_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
