// ctest-labels: slow
// How close rigcal's accuracy comes to the Cramer-Rao bound on the sample rig.
//
// The sample sweep's geometry (car-roof-4 in the room, 24 stop-and-go stops, 2 deg wobble, seed
// 2024: sample_data/README.md) simulated noise-free; every trial adds fresh isotropic Gaussian
// noise (sigma = 0.02 m, every lidar) to every lidar-frame point, associates by the simulator's
// plane_id (the association is not what is being measured), and calibrates with the joint BA from
// one fixed start. The bound of each extrinsic is the 6x6 marginal of the inverse Fisher
// information at the truth; for isotropic Gaussian point noise and planes as nuisance parameters
// the Fisher information equals the Laplace information H / (2 sigma^2) of the eigenvalue cost on
// the noise-free points at the truth (docs/benchmarks.md "Cramer-Rao bound").
// Run with: ctest --test-dir build -R CramerRao --output-on-failure
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "rigcal/core/covariance.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"
#include "rigcal/sim/simulator.h"
#include "support/covariance_forms.h"

using namespace rigcal;

namespace {

constexpr double kSigma = 0.02;  // [m]
constexpr int kTrials = 24;

struct SampleRig {
  sim::SimulationResult sim;
  RigState truth;
};

const SampleRig& sampleRig() {
  static const SampleRig rig = [] {
    SampleRig out;
    sim::SimulationSettings s;
    s.rig = sim::builtinRig("car-roof-4");
    s.scene.kind = sim::SceneKind::kRoom;
    s.sweep.stops = 24;
    s.sweep.wobble_deg = 2.0;
    s.seed = 2024;
    s.noise.scale = 0.0;  // noise-free: every trial draws its own
    s.num_threads = 2;
    out.sim = sim::simulate(s);
    EXPECT_TRUE(out.sim.ok) << out.sim.message;
    for (const auto stamp : out.sim.keyframe_stamps_ns) out.truth.T_W_B.push_back(out.sim.T_W_B(stamp));
    for (const auto& l : out.sim.lidars) out.truth.T_B_L.push_back(l.T_B_L);
    return out;
  }();
  return rig;
}

// One feature per plane_id, one cluster per (keyframe, lidar) scan that sees it; noise of the
// given sigma added to every point in the lidar frame (0: the noise-free points).
Features labelFeatures(const sim::SimulationResult& sim, double sigma, std::mt19937* rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  std::map<int, std::map<std::pair<int, int>, PointCluster>> by_label;
  for (std::size_t k = 0; k < sim.lidars.size(); ++k) {
    const auto& l = sim.lidars[k];
    for (std::size_t j = 0; j < l.scans.size(); ++j) {
      const Scan& scan = l.scans[j];
      std::map<int, std::vector<Vec3>> pts;
      for (std::size_t i = 0; i < scan.size(); ++i) {
        const int label = scan.label[i];
        if (label < 0) continue;
        Vec3 p = scan.points.col(static_cast<Eigen::Index>(i)).cast<double>();
        if (sigma > 0.0) p += sigma * Vec3(n01(*rng), n01(*rng), n01(*rng));
        pts[label].push_back(p);
      }
      for (const auto& [label, v] : pts) {
        Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(v.size()));
        for (std::size_t c = 0; c < v.size(); ++c) m.col(static_cast<Eigen::Index>(c)) = v[c];
        by_label[label][{static_cast<int>(j), static_cast<int>(k)}] = PointCluster::fromPoints(m);
      }
    }
  }
  Features out;
  for (const auto& [label, obs] : by_label) {
    if (obs.size() < 2) continue;
    Feature f;
    f.label = label;
    for (const auto& [jk, c] : obs) {
      ClusterObservation o;
      o.keyframe = jk.first;
      o.lidar = jk.second;
      o.cluster = c;
      f.observations.push_back(o);
    }
    out.push_back(std::move(f));
  }
  return out;
}

RigProblemSettings problemSettings(int K) {
  RigProblemSettings s;
  s.robust.kernel = RobustKernel::kNone;  // Gaussian noise, exact association: the ML cost
  s.noise_sigma_m.assign(K, kSigma);
  s.num_threads = 2;
  return s;
}

}  // namespace

TEST(CramerRao, MonteCarloRmseWithinBoundOnSampleRig) {
  const SampleRig& rig = sampleRig();
  ASSERT_TRUE(rig.sim.ok);
  const int M = static_cast<int>(rig.truth.T_W_B.size()), K = static_cast<int>(rig.truth.T_B_L.size());

  // The bound: Fisher information at the truth (noise-free points), marginal per extrinsic.
  const Features clean = labelFeatures(rig.sim, 0.0, nullptr);
  RigProblem clean_problem(clean, M, K, problemSettings(K));
  const Eigen::MatrixXd info = test::laplaceInformation(clean_problem, rig.truth);
  const Eigen::MatrixXd crb = info.inverse();
  std::vector<double> bound_rot(K, 0.0), bound_trans(K, 0.0);
  for (int k = 1; k < K; ++k) {
    const Mat6 c = marginalBlock(crb, clean_problem.extrinsicIndex(k));
    bound_rot[k] = std::sqrt(c.topLeftCorner<3, 3>().trace());
    bound_trans[k] = std::sqrt(c.bottomRightCorner<3, 3>().trace());
  }

  // One start for every trial: the sample config's 3 deg / 0.1 m extrinsic error, poses 0.5 deg / 5 cm.
  RigState start = rig.truth;
  for (int k = 1; k < K; ++k) start.T_B_L[k] = sim::perturbExtrinsic(rig.truth.T_B_L[k], 3.0, 0.1, 100 + k);
  for (int j = 1; j < M; ++j) start.T_W_B[j] = sim::perturbExtrinsic(rig.truth.T_W_B[j], 0.5, 0.05, 200 + j);

  std::vector<double> se_rot(K, 0.0), se_trans(K, 0.0);
  int converged = 0;
  for (int t = 0; t < kTrials; ++t) {
    std::mt19937 rng(9000 + t);
    const Features noisy = labelFeatures(rig.sim, kSigma, &rng);
    RigProblem problem(noisy, M, K, problemSettings(K));
    RigObjective objective(problem, start);
    LmSettings lm;
    lm.max_iterations = 50;
    const LmResult res = solveLm(objective, lm);
    converged += res.converged();
    for (int k = 1; k < K; ++k) {
      const Vec6 d = boxminus(rig.truth.T_B_L[k], objective.state().T_B_L[k]);
      se_rot[k] += d.head<3>().squaredNorm() / kTrials;
      se_trans[k] += d.tail<3>().squaredNorm() / kTrials;
    }
  }
  EXPECT_EQ(converged, kTrials);

  std::printf("Cramer-Rao on the sample rig (%d trials, sigma %.3f m, %zu plane features):\n", kTrials, kSigma,
              clean.size());
  std::printf("  lidar  %-8s | RMSE rot [deg] | CRB rot [deg] | ratio | RMSE trans [mm] | CRB trans [mm] | ratio\n",
              "name");
  for (int k = 1; k < K; ++k) {
    const double rmse_r = std::sqrt(se_rot[k]), rmse_t = std::sqrt(se_trans[k]);
    const double ratio_r = rmse_r / bound_rot[k], ratio_t = rmse_t / bound_trans[k];
    std::printf("  %5d  %-8s | %14.5f | %13.5f | %5.3f | %15.4f | %14.4f | %5.3f\n", k,
                rig.sim.lidars[k].name.c_str(), rmse_r * 180.0 / M_PI, bound_rot[k] * 180.0 / M_PI, ratio_r,
                1e3 * rmse_t, 1e3 * bound_trans[k], ratio_t);
    EXPECT_LE(ratio_r, 1.25) << rig.sim.lidars[k].name << " rotation";
    EXPECT_LE(ratio_t, 1.25) << rig.sim.lidars[k].name << " translation";
  }
}
