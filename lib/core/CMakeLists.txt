# rigcal::core - the mathematics. Eigen only: no I/O, no PCL/YAML/OpenCV, no globals, no printing.
rigcal_library(core DEPS Eigen3::Eigen Threads::Threads)
