# tests/fuzz: libFuzzer targets, only with FASTRACK_FUZZ=ON and clang.
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DFASTRACK_FUZZ=ON
# Each target compiles its own copy of the sources it exercises with
# -fsanitize=fuzzer,address,undefined, so the code under test carries coverage
# instrumentation whatever flags the project's libraries were built with.
# A short run of each is a ctest test (<target>_smoke); new inputs go to the build tree.
if(NOT FASTRACK_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "FASTRACK_FUZZ needs clang (libFuzzer); the fuzz targets are not built")
  return()
endif()

set(FASTRACK_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

# fastrack_fuzz(NAME SOURCES .. LIBS .. CORPUS dir [RUNS n])
function(fastrack_fuzz name)
  cmake_parse_arguments(ARG "" "CORPUS;RUNS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE fastrack_build_flags ${ARG_LIBS})
  target_compile_options(${name} PRIVATE ${FASTRACK_FUZZ_FLAGS} -g)
  target_link_options(${name} PRIVATE ${FASTRACK_FUZZ_FLAGS})
  if(NOT ARG_RUNS)
    set(ARG_RUNS 20000)
  endif()
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${name})
  file(MAKE_DIRECTORY ${work})
  set(seeds)
  if(ARG_CORPUS)
    set(seeds ${ARG_CORPUS})
  endif()
  add_test(NAME ${name}_smoke COMMAND ${name} -runs=${ARG_RUNS} -seed=1 -max_len=512 ${work} ${seeds})
  set_tests_properties(${name}_smoke PROPERTIES TIMEOUT 300)
endfunction()

get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(src ${root}/drivers)
file(GLOB fuzz_protocol_sources CONFIGURE_DEPENDS ${src}/protocol/src/*.cpp ${root}/core/src/*.cpp)

fastrack_fuzz(fuzz_gx2_parser
  SOURCES fuzz_gx2_parser.cpp ${fuzz_protocol_sources}
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/gx2)
target_include_directories(fuzz_gx2_parser PRIVATE ${src}/protocol/include ${root}/core/include)

fastrack_fuzz(fuzz_candump
  SOURCES fuzz_candump.cpp ${fuzz_protocol_sources}
    ${src}/session/src/imu_log.cpp ${src}/session/src/session_error.cpp
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/candump)
target_include_directories(fuzz_candump PRIVATE ${src}/protocol/include
  ${src}/session/include ${root}/core/include)

# The Open Protocol framer and parsers (drivers/toolctl: the bytes a tool controller sends).
fastrack_fuzz(fuzz_open_protocol
  SOURCES fuzz_open_protocol.cpp ${src}/toolctl/src/op_frame.cpp ${src}/toolctl/src/op_messages.cpp
    ${src}/toolctl/src/op_result.cpp
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/open_protocol)
target_include_directories(fuzz_open_protocol PRIVATE ${src}/toolctl/include)

# The station loader's target belongs to config/ (fuzz_station.cpp, its own helper).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_station.cpp)
  file(GLOB fuzz_config_sources CONFIGURE_DEPENDS ${root}/config/src/*.cpp)
  fastrack_fuzz(fuzz_station
    SOURCES fuzz_station.cpp ${fuzz_config_sources}
    LIBS tomlplusplus::tomlplusplus
    CORPUS ${root}/config/stations)
  target_include_directories(fuzz_station PRIVATE ${root}/config/include)
endif()
