# rigcal::io - files and formats only: point files, config, sweep directory, results, poses, merged
# clouds, integration snippets, report and its images. PCL (point files), yaml-cpp and OpenCV stay
# PRIVATE: no third-party type appears in a rigcal/io/ header.
rigcal_library(io DEPS rigcal::core
  PRIVATE_DEPS ${PCL_LIBRARIES} yaml-cpp ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(rigcal_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rigcal_io PRIVATE ${PCL_DEFINITIONS})
# ROS bag readers (lib/io/src/bag, docs/input-formats.md "ROS bags"): the decompressors and SQLite
# stay PRIVATE (rigcalConfig.cmake finds them again for consumers of the static library). Their
# imported targets are global so the fuzz build's parser library (tests/fuzz) links the same ones.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RIGCAL_ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
pkg_check_modules(RIGCAL_LZ4 REQUIRED IMPORTED_TARGET GLOBAL liblz4)
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
set_target_properties(BZip2::BZip2 SQLite::SQLite3 PROPERTIES IMPORTED_GLOBAL TRUE)
target_link_libraries(rigcal_io PRIVATE PkgConfig::RIGCAL_ZSTD PkgConfig::RIGCAL_LZ4 BZip2::BZip2 SQLite::SQLite3)
rigcal_install_library(io)
