# rigcal::io - files and formats only: point files, config, sweep directory, results, poses, merged
# clouds, integration snippets, report and its images. PCL (point files), yaml-cpp and OpenCV stay
# PRIVATE: no third-party type appears in a rigcal/io/ header.
rigcal_library(io DEPS rigcal::core
  PRIVATE_DEPS ${PCL_LIBRARIES} yaml-cpp ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(rigcal_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rigcal_io PRIVATE ${PCL_DEFINITIONS})
rigcal_install_library(io)
