# rigcal::io - point files, config, results, images, report. PCL, yaml-cpp and OpenCV stay PRIVATE:
# no third-party type appears in a header that other code includes.
rigcal_library(io DEPS rigcal::core
  PRIVATE_DEPS ${PCL_LIBRARIES} yaml-cpp ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
if(TARGET rigcal_io)
  get_target_property(_type rigcal_io TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(rigcal_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
    target_compile_definitions(rigcal_io PRIVATE ${PCL_DEFINITIONS})
  endif()
endif()

# ROS bag readers (lib/io/src/bag, docs/input-formats.md "ROS bags"): headers under include/rigcal/io/bag;
# the decompressors and SQLite stay PRIVATE.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RIGCAL_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(RIGCAL_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
target_include_directories(rigcal_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(rigcal_io PRIVATE PkgConfig::RIGCAL_ZSTD PkgConfig::RIGCAL_LZ4 BZip2::BZip2 SQLite::SQLite3)
