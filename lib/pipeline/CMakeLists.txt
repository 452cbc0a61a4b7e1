# rigcal::pipeline - orchestration: keyframes -> initial guess -> association -> staged optimisation
# -> covariance -> result. Ceres for the initial-guess problems (PRIVATE). No PCL here.
rigcal_library(pipeline DEPS rigcal::core rigcal::search
  PRIVATE_DEPS Ceres::ceres spdlog::spdlog)
rigcal_install_library(pipeline)
