# tools/: the `fastrack` command (one subcommand per file in tools/fastrack/,
# registered with CLI11 at start-up) over small libraries in tools/*/.
set_property(GLOBAL PROPERTY FASTRACK_TOOL_LIBS "")
file(GLOB tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${tool_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

file(GLOB fastrack_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fastrack/*.cpp)
get_property(tool_libs GLOBAL PROPERTY FASTRACK_TOOL_LIBS)
add_executable(fastrack ${fastrack_sources})
target_include_directories(fastrack PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fastrack)
target_link_libraries(fastrack PRIVATE fastrack_build_flags CLI11::CLI11 Boost::boost Threads::Threads ${tool_libs})
