# rigcal::pipeline - orchestration: ingest -> keyframes -> initial guess -> association ->
# staged optimisation -> covariance -> outputs.
add_library(rigcal_pipeline INTERFACE)
add_library(rigcal::pipeline ALIAS rigcal_pipeline)
target_link_libraries(rigcal_pipeline INTERFACE rigcal::core rigcal::io rigcal::sim)
