# rigcal::bench - the benchmark baselines (per-point, 4-point, Ceres plane adjustment, GICP
# calibration) and the suites behind `rigcal bench`. Never linked into the product libraries.
rigcal_library(bench DEPS rigcal::pipeline rigcal::sim rigcal::search rigcal::io rigcal::core
  PRIVATE_DEPS Ceres::ceres)
# The read suite's bench-only rosbag2 writer (bench/src/read_throughput_writers.cpp).
find_package(SQLite3 REQUIRED)
target_link_libraries(rigcal_bench PRIVATE SQLite::SQLite3)
