# rigcal::sim - rig simulator (scenes, lidar models, sweeps, noise). Depends on core only.
rigcal_library(sim DEPS rigcal::core)
