# rigcal::sim - rig simulator (scenes, lidar models, sweeps, noise). Depends on core only.
add_library(rigcal_sim INTERFACE)
add_library(rigcal::sim ALIAS rigcal_sim)
target_link_libraries(rigcal_sim INTERFACE rigcal::core)
