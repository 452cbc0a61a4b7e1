# The rigcal command line: thin, parses options, calls io::load -> pipeline::calibrate -> io::write,
# maps errors to exit codes. Every apps/cmd_<name>.cpp is one subcommand, registered in main.cpp.
file(GLOB _commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(rigcal main.cpp read_capture.cpp ${_commands})
target_include_directories(rigcal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rigcal PRIVATE rigcal::pipeline rigcal::io rigcal::sim rigcal::bench
  CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
rigcal_warnings(rigcal)
install(TARGETS rigcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT bin)
