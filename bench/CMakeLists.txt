# rigcal::bench - the benchmark baselines (per-point, 4-point, Ceres plane adjustment, GICP
# calibration) and the suites behind `rigcal bench`. Never linked into the product libraries.
rigcal_library(bench DEPS rigcal::pipeline rigcal::sim rigcal::search rigcal::io rigcal::core
  PRIVATE_DEPS Ceres::ceres)
# The read suite's bench-only bag writers (bench/src/read_throughput_writers.cpp): rosbag2 SQLite,
# and zstd / lz4 / bzip2 for the compressed chunks.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(RIGCAL_BENCH_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(RIGCAL_BENCH_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(BZip2 REQUIRED)
target_link_libraries(rigcal_bench PRIVATE SQLite::SQLite3 PkgConfig::RIGCAL_BENCH_ZSTD PkgConfig::RIGCAL_BENCH_LZ4
  BZip2::BZip2)
