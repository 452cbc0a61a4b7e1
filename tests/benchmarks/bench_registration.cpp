// Registration solvers: FS3R vs Umeyama/SVD vs Horn's 4x4 eigen-solver (3-D), and the Cayley
// n-D solver vs SVD. Run: build/bin/bench_registration (results in docs/benchmarks.md).
#include "rigcal/core/registration/cayley.h"
#include "rigcal/core/registration/fs3r.h"
#include "rigcal/core/registration/umeyama.h"

#include <benchmark/benchmark.h>

#include <Eigen/QR>

#include <random>

namespace {

using namespace rigcal;
using namespace rigcal::registration;

struct Problem3 {
  Eigen::Matrix3Xd source, target;
  Eigen::VectorXd weights;
};

Problem3 make3(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  Problem3 p;
  const Mat3 R = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  p.source.resize(3, count);
  p.target.resize(3, count);
  p.weights.resize(count);
  for (int i = 0; i < count; ++i) {
    p.source.col(i) = Vec3(n(rng), n(rng), n(rng)) * 2.0;
    p.target.col(i) = R * p.source.col(i) + Vec3(1, 2, 3) + 0.01 * Vec3(n(rng), n(rng), n(rng));
    p.weights(i) = u(rng);
  }
  return p;
}

/// A pool of cross-covariances so that the solve-only timing is not one cached input.
std::vector<Mat3> hPool(int count) {
  std::vector<Mat3> pool;
  for (std::uint32_t s = 0; s < 64; ++s) {
    const Problem3 p = make3(count, s);
    pool.push_back(crossCovariance(p.source, p.target, p.weights).H);
  }
  return pool;
}

template <typename Solve>
void solveOnly(benchmark::State& state, Solve solve) {
  const std::vector<Mat3> pool = hPool(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  for (auto _ : state) {
    Mat3 R = solve(pool[i++ & 63]);
    benchmark::DoNotOptimize(R);
  }
}

void BM_SolveFs3r(benchmark::State& s) { solveOnly(s, [](const Mat3& H) { return fs3rRotation(H).R; }); }
void BM_SolveSvd(benchmark::State& s) { solveOnly(s, [](const Mat3& H) { return umeyamaRotation3(H); }); }
void BM_SolveHorn(benchmark::State& s) { solveOnly(s, [](const Mat3& H) { return hornRotation3(H); }); }

template <typename Solve>
void total(benchmark::State& state, Solve solve) {
  const Problem3 p = make3(static_cast<int>(state.range(0)), 7);
  for (auto _ : state) {
    const CrossCovariance3 cc = crossCovariance(p.source, p.target, p.weights);
    Rigid3 r = completeWithTranslation(cc, solve(cc.H), Status::kOk);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_TotalFs3r(benchmark::State& s) { total(s, [](const Mat3& H) { return fs3rRotation(H).R; }); }
void BM_TotalSvd(benchmark::State& s) { total(s, [](const Mat3& H) { return umeyamaRotation3(H); }); }
void BM_TotalHorn(benchmark::State& s) { total(s, [](const Mat3& H) { return hornRotation3(H); }); }

#define RANGE_N ->RangeMultiplier(10)->Range(10, 100000)
BENCHMARK(BM_SolveFs3r) RANGE_N;
BENCHMARK(BM_SolveSvd) RANGE_N;
BENCHMARK(BM_SolveHorn) RANGE_N;
BENCHMARK(BM_TotalFs3r) RANGE_N;
BENCHMARK(BM_TotalSvd) RANGE_N;
BENCHMARK(BM_TotalHorn) RANGE_N;

// ---- n-D: Cayley vs SVD, N = 1000 points, noise variance 1e-4 ----
struct ProblemN {
  Eigen::MatrixXd source, target;
};

ProblemN makeN(int n, int count) {
  std::mt19937 rng(static_cast<std::uint32_t>(n));
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A(i) = g(rng);
  Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
  if (Q.determinant() < 0) Q.col(0) *= -1.0;
  ProblemN p;
  p.source.resize(n, count);
  for (int i = 0; i < n * count; ++i) p.source(i) = g(rng);
  p.target = Q * p.source;
  for (int i = 0; i < n * count; ++i) p.target(i) += 0.01 * g(rng);
  return p;
}

constexpr int kNdPoints = 1000;

void BM_NdSvd(benchmark::State& state) {
  const ProblemN p = makeN(static_cast<int>(state.range(0)), kNdPoints);
  for (auto _ : state) {
    RigidN r = umeyama(p.source, p.target);
    benchmark::DoNotOptimize(r);
  }
}

void cayleyBench(benchmark::State& state, CayleySolve solve, int refinements) {
  const ProblemN p = makeN(static_cast<int>(state.range(0)), kNdPoints);
  CayleySettings s;
  s.solve = solve;
  s.max_refinements = refinements;
  int used = 0;
  for (auto _ : state) {
    CayleyResult r = cayleyRegistration(p.source, p.target, {}, s);
    used = r.refinements;
    benchmark::DoNotOptimize(r);
  }
  state.counters["refinements"] = used;
}

void BM_NdCayleyLyapunovOneShot(benchmark::State& s) { cayleyBench(s, CayleySolve::kLyapunov, 0); }
void BM_NdCayleyLyapunovRefined(benchmark::State& s) { cayleyBench(s, CayleySolve::kLyapunov, 10); }
void BM_NdCayleyDenseOneShot(benchmark::State& s) { cayleyBench(s, CayleySolve::kDenseNormalEquations, 0); }

#define RANGE_D ->DenseRange(3, 6, 3)->DenseRange(10, 30, 10)
BENCHMARK(BM_NdSvd) RANGE_D;
BENCHMARK(BM_NdCayleyLyapunovOneShot) RANGE_D;
BENCHMARK(BM_NdCayleyLyapunovRefined) RANGE_D;
BENCHMARK(BM_NdCayleyDenseOneShot) RANGE_D;

}  // namespace

BENCHMARK_MAIN();
