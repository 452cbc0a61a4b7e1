// Rotation and candidate searches of the automatic initial guess (docs/initial-guess.md): the
// candidate X = T_B_L sets (a cubic grid of rotations about a guess, the circle about the sweep
// axis, rotations matching surface normals to the base map's) and their scoring by the overlap
// fit against the base map (overlap_fit.h). Frames: W = first keyframe, X = T_B_L. Units:
// metres, radians inside, the settings in degrees.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "rigcal/core/registration/hand_eye.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/settings/initial_guess_settings.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/overlap_fit.h"
#include "rigcal/pipeline/thread_budget.h"

namespace rigcal {

/// Distance of a refined candidate's score: its share of points within this of the map [m].
inline constexpr double kRefinedScoreDistanceM = 0.1;

struct SearchResult {
  OverlapResult best;       ///< after the coarse refinement (share within kRefinedScoreDistanceM); share < 0: none
  std::size_t winner = 0;   ///< index of the winning candidate
  double best_coarse_share = 0.0;
};

/// Scores every candidate X by a short overlap fit of the coarse scans against the map's coarse
/// copy (BaseMap::coarse, when it has one; static_candidate_iterations,
/// gate from coarse_gate_m down to kCandidateMinGateM, share within static_score_distance_m), by
/// successive halving: all candidates take 1 step, then the better half by share 2, 4, ... steps in
/// all, never fewer than kHalvingFloorPerRefined x static_refine_candidates (and `always`); then
/// refines the best static_refine_candidates (and `always`, if given) on the coarse then the
/// fine scans (kRefineIterations each), and returns the refined candidate with the largest share
/// within kRefinedScoreDistanceM; with `always`, within kCandidateShareTie of it the lower
/// candidate index wins (the caller's preferred candidate first). Only the coarse-refined
/// candidates within fine_share_margin of the best coarse-refined share (and `always`) get the
/// fine fit (infinity: all of them). The fits of each step run on the budget's threads; the
/// result does not depend on their count.
inline constexpr double kCandidateMinGateM = 0.2;
inline constexpr double kCandidateHuberM = 0.1;
inline constexpr int kRefineIterations = 30;
inline constexpr double kRefineCoarseGateM = 0.5, kRefineCoarseMinGateM = 0.1;  ///< [m]
inline constexpr double kRefineFineGateM = 0.3, kRefineFineMinGateM = 0.05;     ///< [m]
inline constexpr double kRefineHuberM = 0.05;                                   ///< [m]
inline constexpr double kCandidateShareTie = 0.01;                              ///< [-]
inline constexpr double kDefaultCandidateGateM = 1.0;                           ///< [m]
inline constexpr int kHalvingFloorPerRefined = 2;
SearchResult searchCandidates(const std::vector<SE3>& candidates, const PlacedScans& scans, const BaseMap& map,
                              const InitialGuessSettings& settings, std::optional<std::size_t> always,
                              double coarse_gate_m = kDefaultCandidateGateM,
                              double fine_share_margin = std::numeric_limits<double>::infinity(),
                              ThreadBudget threads = 1);

/// Rotation candidates for X when the motions cannot give one (the lidar's own odometry slipped):
/// surface normals do not depend on the translation, so every rotation R of a cubic grid over all
/// of SO(3) is scored by the share of the lidar's planar normals, from keyframes spread over the
/// sweep and turned into the world by R_W_B(j) R, that point along a direction the base map has.
/// A room's normals are symmetric under some turns, so the best normal_search_candidates local
/// maxima at least normal_search_separation_deg apart are returned, for the overlap fit to tell
/// apart. The lidar's normals: kNormalSearchVoxelM voxels, kNormalSearchNeighbors neighbours, about
/// kNormalSearchNormalsPerScan per keyframe.
inline constexpr double kNormalSearchVoxelM = 0.2;
inline constexpr int kNormalSearchNeighbors = 12;
inline constexpr Eigen::Index kNormalSearchNormalsPerScan = 300;
std::vector<Mat3> normalRotationCandidates(const KeyframedCapture& capture, int k, const BaseMap& map,
                                           const InitialGuessSettings& settings, ThreadBudget threads = 1);

/// Static captures: rotations Exp(v) R0 for v on a cubic grid of static_search_step_deg inside
/// the ball of `radius_rad`, each scored by the mean base-map normal density (DirectionDensity:
/// cubic cells of about normal_search_cell_deg on the unit sphere, smoothed over the neighbouring
/// cells, 1 = the most common direction) at the lidar's planar normals turned into the world
/// (about kStaticSearchNormals per keyframe, normal_search_keyframes keyframes). Normals do not
/// depend on the translation, so this needs no lever arm. The best static_search_candidates at
/// least normal_search_separation_deg apart are returned, best first. Both grids are scored on
/// the budget's threads; the candidates do not depend on their count.
inline constexpr Eigen::Index kStaticSearchNormals = 500;
std::vector<Mat3> staticNormalRotationCandidates(const KeyframedCapture& capture, int k, const BaseMap& map,
                                                 const Mat3& R0, double radius_rad, const InitialGuessSettings& settings,
                                                 ThreadBudget threads = 1);

/// The dominant axis of a sequence of rotations: the largest eigenvector of sum w w^T over their
/// rotation vectors w = Log(R), signed along their sum; nullopt when they barely rotate (the trace
/// below kMinPrincipalAxisDeg squared).
inline constexpr double kMinPrincipalAxisDeg = 1.0;
std::optional<Vec3> principalAxis(const std::vector<Mat3>& rotations);

/// The circle R_a(phi) R_0 about the sweep axis a (R_0 taking the lidar's axis b onto a), phi every
/// axis_search_step_deg, translation from the hand-eye equations for that rotation (zero when not
/// finite or longer than max_rig_extent_m).
std::vector<SE3> sweepAxisCandidates(const std::vector<MotionPair>& pairs, const Vec3& axis_a, const Vec3& axis_b,
                                     const InitialGuessSettings& settings);

}  // namespace rigcal
