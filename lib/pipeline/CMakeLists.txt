# rigcal::pipeline - orchestration: ingest -> keyframes -> initial guess -> association ->
# staged optimisation -> covariance -> outputs. Ceres for the initial-guess problems. No PCL here.
rigcal_library(pipeline DEPS rigcal::core rigcal::io rigcal::sim
  PRIVATE_DEPS Ceres::ceres spdlog::spdlog)
