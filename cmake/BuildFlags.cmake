# Interface target carrying the project's warning and sanitizer flags.
add_library(fastrack_build_flags INTERFACE)
target_compile_options(fastrack_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Wunused -Woverloaded-virtual -Wconversion -Wsign-conversion
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(FASTRACK_WERROR)
  target_compile_options(fastrack_build_flags INTERFACE -Werror)
endif()
if(FASTRACK_SANITIZE)
  target_compile_options(fastrack_build_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(fastrack_build_flags INTERFACE -fsanitize=address,undefined)
endif()

# Third-party headers are included as SYSTEM so their warnings do not fail our build.
function(fastrack_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE fastrack_build_flags ${ARG_PRIVATE})
endfunction()
