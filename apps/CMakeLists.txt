# The rigcal command line: thin, parses options, calls lib/pipeline, maps errors to exit codes.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rigcal_version.h @ONLY)
# Every apps/cmd_<name>.cpp is one subcommand, registered in main.cpp.
file(GLOB _commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(rigcal main.cpp ${_commands})
target_include_directories(rigcal PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rigcal PRIVATE rigcal::pipeline CLI11::CLI11 spdlog::spdlog)
target_link_libraries(rigcal PRIVATE nlohmann_json::nlohmann_json)  # regress --json
rigcal_warnings(rigcal)
