# The rigcal command line: thin, parses options, calls lib/pipeline, maps errors to exit codes.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rigcal_version.h @ONLY)
add_executable(rigcal
  main.cpp
  cmd_simulate.cpp
)
target_include_directories(rigcal PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rigcal PRIVATE rigcal::pipeline CLI11::CLI11 spdlog::spdlog)
rigcal_warnings(rigcal)
