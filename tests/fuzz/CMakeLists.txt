# libFuzzer targets (docs/reliability.md "Fuzzing"), built when RIGCAL_FUZZ is on and the compiler
# is clang: every tests/fuzz/fuzz_<name>.cpp becomes build/bin/fuzz_<name>. The rigcal sources
# they reach get coverage instrumentation and ASan + UBSan; the fuzz executables link libFuzzer's
# main. scripts/fuzz.sh configures a separate clang build (build-fuzz) and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "RIGCAL_FUZZ needs clang (libFuzzer); found ${CMAKE_CXX_COMPILER_ID}: no fuzz targets. "
                  "Configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does).")
  return()
endif()

set(RIGCAL_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
# The targets reach only the parsers, so they link one instrumented library of exactly the sources
# they reach rather than all of rigcal_core and rigcal_io: the solver, covariance and registration
# sources took most of this sanitizer build and no fuzz input can reach them. A parser that starts
# calling into another source fails this link, and the source is added here.
set(_core ${PROJECT_SOURCE_DIR}/lib/core/src)
set(_io ${PROJECT_SOURCE_DIR}/lib/io/src)
add_library(rigcal_fuzz_parsers STATIC
  ${_core}/se3.cpp ${_core}/settings/settings_valid.cpp ${_core}/settings/calibrate_settings_valid.cpp
  ${_core}/voxel/voxel_settings.cpp
  ${_io}/config.cpp ${_io}/config_sections.cpp
  ${_io}/point_file.cpp ${_io}/pcd_file.cpp ${_io}/ply_file.cpp
  ${_io}/bag/bag_fail.cpp ${_io}/bag/byte_source.cpp ${_io}/bag/chunk_merger.cpp ${_io}/bag/decompress.cpp
  ${_io}/bag/mcap_reader.cpp ${_io}/bag/mcap_records.cpp ${_io}/bag/merged_reader.cpp ${_io}/bag/open_bag.cpp
  ${_io}/bag/ros1_reader.cpp ${_io}/bag/rosbag2_sqlite_reader.cpp ${_io}/bag/message_header.cpp
  ${_io}/bag/point_cloud2_decoder.cpp)
target_include_directories(rigcal_fuzz_parsers PUBLIC
  ${PROJECT_SOURCE_DIR}/lib/core/include ${PROJECT_BINARY_DIR}/lib/core/generated
  ${PROJECT_SOURCE_DIR}/lib/io/include ${_io})
target_include_directories(rigcal_fuzz_parsers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(rigcal_fuzz_parsers PRIVATE ${PCL_DEFINITIONS})
target_compile_options(rigcal_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link ${RIGCAL_FUZZ_SANITIZERS})
target_compile_features(rigcal_fuzz_parsers PUBLIC cxx_std_17)
set_target_properties(rigcal_fuzz_parsers PROPERTIES CXX_EXTENSIONS OFF)
target_link_libraries(rigcal_fuzz_parsers PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE ${PCL_LIBRARIES} yaml-cpp PkgConfig::RIGCAL_ZSTD PkgConfig::RIGCAL_LZ4 BZip2::BZip2 SQLite::SQLite3)

file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(RIGCAL_FUZZ_TARGETS "")
foreach(src ${_fuzzers})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rigcal_fuzz_parsers)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${RIGCAL_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${RIGCAL_FUZZ_SANITIZERS})
  rigcal_warnings(${name})
  list(APPEND RIGCAL_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzz_targets DEPENDS ${RIGCAL_FUZZ_TARGETS})
