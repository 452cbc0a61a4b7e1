# rigcal::core - the mathematics. Eigen only: no I/O, no PCL/YAML/OpenCV, no globals, no printing.
add_library(rigcal_core
  se3.cpp
  cluster.cpp
)
add_library(rigcal::core ALIAS rigcal_core)
target_include_directories(rigcal_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(rigcal_core PUBLIC Eigen3::Eigen Threads::Threads)
rigcal_warnings(rigcal_core)
