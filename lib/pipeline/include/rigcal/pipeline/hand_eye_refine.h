// Robust refinement of the hand-eye A X = X B (Ceres, Huber on both residuals), started from the
// closed form of rigcal/core/registration/hand_eye.h. Frames: X = T_B_L. Units: metres, radians
// inside, the settings' thresholds in degrees and metres.
#pragma once

#include <vector>

#include "rigcal/core/registration/hand_eye.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/settings/initial_guess_settings.h"

namespace rigcal {

/// Robust refinement of X over all pairs (Ceres, Huber on both residuals), from `initial`.
HandEyeResult refineHandEye(const std::vector<MotionPair>& pairs, const SE3& initial,
                            const HandEyeSettings& settings = {});

}  // namespace rigcal
