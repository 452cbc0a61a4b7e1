# rigcal::sim - rig simulator (scenes, lidar models, sweeps, noise) and its rig YAML. Core only, plus
# yaml-cpp PRIVATE for the rig files.
rigcal_library(sim DEPS rigcal::core PRIVATE_DEPS yaml-cpp)
rigcal_install_library(sim)
