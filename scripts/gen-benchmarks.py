#!/usr/bin/env python3
"""Writes docs/benchmarks.md from `rigcal bench --suite S --json`.

    python3 scripts/gen-benchmarks.py [--rigcal build/bin/rigcal] [--quick] [--json-dir DIR]
                                      [--from-json DIR] [--out docs/benchmarks.md]

Runs the solver, association, registration, pipeline and read suites from the repository root (the
solver suite reads sample_data/), keeps each suite's JSON (--json-dir), and renders: the machine
(lscpu model, cores, memory), the commands, the solver suite's own tables, a generic table
renderer for the other suites ({"suite", "tables": [{"title", "columns", "rows"}], "notes"}), and
the hand-written method / fairness prose below. A suite whose run exits non-zero is skipped and
the document says so. --from-json DIR renders saved <suite>.json files instead of running those
suites (suites without a saved file are run).
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import time

SUITES = ["solver", "association", "registration", "pipeline", "read"]


def machine():
    info = {"model": "?", "cores": os.cpu_count(), "memory_gb": None}
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "Model name":
                info["model"] = value.strip()
            elif key.strip() == "CPU(s)":
                info["cores"] = int(value.strip())
    except (OSError, subprocess.CalledProcessError, ValueError):
        pass
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    info["memory_gb"] = int(line.split()[1]) / 1024 / 1024
    except OSError:
        pass
    try:
        info["load"] = os.getloadavg()[0]
    except OSError:
        info["load"] = None
    return info


def run_suite(rigcal, suite, quick):
    cmd = [rigcal, "bench", "--suite", suite, "--json"] + (["--quick"] if quick else [])
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return cmd, None, f"exit {p.returncode}: {p.stderr.strip()[:300]}", wall
    try:
        return cmd, json.loads(p.stdout), None, wall
    except json.JSONDecodeError as e:
        return cmd, None, f"output is not one JSON object ({e})", wall


def fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float) and v.is_integer() and abs(v) < 1e12:
        v = int(v)
    if isinstance(v, int):
        return f"{v:,}".replace(",", " ")
    if isinstance(v, float):
        if abs(v) >= 1000:
            return f"{v:,.0f}".replace(",", " ")
        return f"{v:.{digits}g}"
    return str(v)


ORDER = ["rigcal", "per_point", "4point", "plane_adjustment", "gicp"]


def ordered(d):
    return sorted(d.items(), key=lambda kv: ORDER.index(kv[0]) if kv[0] in ORDER else len(ORDER))


def ms(s):
    return "-" if s is None else f"{1e3 * s:.3g} ms" if s < 1 else f"{s:.3g} s"


def us(s):
    return "-" if s is None else f"{1e6 * s:.3g} us" if s < 1e-3 else ms(s)


def table(columns, rows):
    out = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(fmt(c) if not isinstance(c, str) else c for c in r) + " |" for r in rows]
    return "\n".join(out)


METHOD_TEXT = {
    "rigcal": "closed-form J/H from the cluster coordinates (eq. 30-31), O(V^2) per feature",
    "per_point": "same cost, J/H by BALM's chain rule through every point, O(N^2) per feature",
    "4point": "per-point on each (keyframe, lidar, feature) reduced to 4 averaged points (mlcc)",
    "plane_adjustment": "planes as unknowns, one point-to-plane residual per point, Ceres SPARSE_SCHUR",
}


def render_solver(j):
    s = j["scene"]
    lines = []
    if s.get("name") == "sample_sweep":
        lines.append(
            f"Scene: **the sample sweep** (`sample_data/`, lidars {', '.join(s.get('lidar_names', []))}), "
            f"{s['keyframes']} keyframes, {fmt(s['features'])} plane features from one voxel association at the "
            f"start, {fmt(s['points'])} associated points, {s['parameters']} parameters. Start: the shipped "
            f"initial extrinsics (max error {s['start_max_error_deg']:.3f} deg / {s['start_max_error_m']:.4f} m) "
            f"and the capture's initial trajectory. Read + association {s['build_s']:.1f} s wall.")
    else:
        lines.append(
            f"Scene: synthetic rig, {s['keyframes']} keyframes, {s['lidars']} lidars, {s['planes']} planes -> "
            f"{s['features']} features, {s['points_per_cluster']} points per cluster, {fmt(s['points'])} points, "
            f"noise {s['noise_m']} m, {s['parameters']} parameters; start error "
            f"{s['start_max_error_deg']:.3f} deg / {s['start_max_error_m']:.4f} m.")
    lines.append("")
    rows = []
    for name, m in ordered(j["methods"]):
        rows.append([f"`{name}`", m["iterations"], m["status"], fmt(m["points"]), ms(m["cpu_per_iteration_s"]),
                     ms(m["total_cpu_s"]), f"{m['max_error_deg']:.5f}", f"{1e3 * m['max_error_m']:.3f}",
                     f"{m['final_cost']:.6g}"])
    lines.append(table(["method", "iterations", "status", "points", "CPU / iteration", "CPU total",
                        "max error [deg]", "max error [mm]", "final cost [m^2]"], rows))
    lines.append("")
    names = s.get("lidar_names") or [str(k) for k in range(s["lidars"])]
    rows = []
    for name, m in ordered(j["methods"]):
        rows.append([f"`{name}`"] + [f"{d:.4f} / {1e3 * t:.2f}" for d, t in zip(m["error_deg"][1:], m["error_m"][1:])])
    lines.append("Per-lidar error against the truth, [deg] / [mm]:")
    lines.append("")
    lines.append(table(["method"] + names[1:], rows))
    lines.append("")
    for sk in j.get("skipped", []):
        lines.append(f"- not run: {sk}")
    if j.get("skipped"):
        lines.append("")
    rows = [[f"`{b}`", p["repeats"], ms(p["rigcal_median_s"]), ms(p["baseline_median_s"]), f"**{p['speedup']:.1f}x**"]
            for b, p in ordered(j["pairs"])]
    lines.append("Pair by pair (one joint iteration at the start state, rigcal and the baseline alternately, "
                 "median thread CPU time):")
    lines.append("")
    lines.append(table(["baseline", "repeats", "rigcal", "baseline", "speedup"], rows))
    lines.append("")
    rows = []
    for p in j["scaling"]:
        ratio = p["per_point_s"] / p["rigcal_s"] if p["per_point_s"] else None
        rows.append([fmt(p["points_per_feature"]), p["clusters"], us(p["rigcal_s"]), us(p["per_point_s"]),
                     fmt(ratio) if ratio else "-"])
    lines.append("Scaling with the points per feature N (one plane feature, V clusters, J and H, CPU):")
    lines.append("")
    lines.append(table(["N", "V", "rigcal", "per_point", "ratio"], rows))
    rig = [p["rigcal_s"] for p in j["scaling"]]
    if rig:
        lines.append("")
        lines.append(f"rigcal from N = {j['scaling'][0]['points_per_feature']} to {j['scaling'][-1]['points_per_feature']}: "
                     f"min {us(min(rig))}, max {us(max(rig))} (spread {100 * (max(rig) / min(rig) - 1):.0f} %).")
    for key, title in (("scaling_keyframes", "keyframes"), ("scaling_features", "features")):
        pts = j.get(key, [])
        if not pts:
            continue
        lines.append("")
        lines.append(f"Scaling with {title} (synthetic scene, one joint iteration = linearise + damped solve + "
                     "one cost; Ceres: one iteration incl. its preprocessing; CPU; `-` = over the time budget):")
        lines.append("")
        rows = [[p["keyframes"], p["planes"], p["features"], fmt(p["points"]), p["parameters"], ms(p["rigcal_s"]),
                 ms(p["per_point_s"]), ms(p["4point_s"]), ms(p["plane_adjustment_s"])] for p in pts]
        lines.append(table(["keyframes", "planes", "features", "points", "parameters", "rigcal", "per_point",
                            "4point", "plane_adjustment"], rows))
    lines.append("")
    lines.append(f"Suite wall time {j['total_s']:.0f} s.")
    lines.append("")
    lines.append("**Against the issue's claims** (computed from these numbers by the script):")
    lines.append("")
    meth, pairs = j["methods"], j["pairs"]

    def check(ok, text):
        lines.append(f"- {'holds' if ok else '**does not hold**'}: {text}")

    if "4point" in pairs:
        check(pairs["4point"]["speedup"] >= 5, f"joint iteration >= 5x faster than 4-point: {pairs['4point']['speedup']:.1f}x")
    if "per_point" in pairs:
        check(pairs["per_point"]["speedup"] >= 50,
              f"joint iteration >= 50x faster than per-point: {pairs['per_point']['speedup']:.0f}x")
    r = meth["rigcal"]
    for b in ("per_point", "4point", "plane_adjustment"):
        if b not in meth:
            continue
        m = meth[b]
        tol = 1e-9
        ok = r["max_error_deg"] <= m["max_error_deg"] + tol and r["max_error_m"] <= m["max_error_m"] + tol
        check(ok, f"rigcal at least as accurate as `{b}`: {r['max_error_deg']:.4f} deg / {1e3 * r['max_error_m']:.2f} mm "
                  f"vs {m['max_error_deg']:.4f} deg / {1e3 * m['max_error_m']:.2f} mm")
    if "plane_adjustment" in pairs:
        check(pairs["plane_adjustment"]["speedup"] > 1,
              f"plane adjustment slower per iteration: {pairs['plane_adjustment']['speedup']:.1f}x")
    if rig:
        check(max(rig) / min(rig) <= 1.2, f"rigcal time per feature flat within 20 % over N: {100 * (max(rig) / min(rig) - 1):.0f} %")
    return "\n".join(lines)


def render_generic(j):
    lines = []
    for t in j.get("tables", []):
        lines.append(f"**{t.get('title', '')}**")
        lines.append("")
        lines.append(table([str(c) for c in t.get("columns", [])], t.get("rows", [])))
        lines.append("")
    for n in j.get("notes", []):
        lines.append(f"- {n}")
    return "\n".join(lines)


PROSE_TOP = """# Benchmarks

Generated by `scripts/gen-benchmarks.py` from `rigcal bench --suite S --json` (do not edit by hand:
edit the script's template and re-run it). rigcal's claim: one point-cluster BA over all
raw points is both faster and more accurate than what calibration tools do today - per-point BA on
a few points per voxel (mlcc), plane adjustment with the planes in the problem, and repeated
pairwise ICP/GICP - and comes close to the Cramer-Rao bound.
"""

PROSE_SOLVER = """## Solver

Code: `rigcal/bench/baselines.h` (per-point and 4-point baselines, the suite),
`rigcal/bench/solver.h`, `bench/src/solver_sample.cpp` (the sample sweep as the scene),
`bench/src/plane_adjustment.cpp` (Ceres), `apps/cmd_bench.cpp`.

**Methods** (every one from the same associations and the same start, single-threaded, no robust
kernel - the baselines have none; LM: `LmSettings` defaults for rigcal / per_point / 4point, Ceres
LM with the same relative cost tolerance 1e-8 and at most 30 iterations for plane adjustment):

| method | what one iteration evaluates |
|---|---|
| `rigcal` | closed-form J/H from the cluster coordinates (BALM2 eq. 30-31, `core/cost.h`), chained to poses + extrinsics (eq. 54); O(V^2) per feature, independent of N |
| `per_point` | the same cost c = N sum lambda_l(A) (eq. 16, 22), J/H by BALM's chain rule through every point (dc/dp_i, d^2c/dp_i dp_j for all pairs, BALM2 III-F); O(N) J, O(N^2) H |
| `4point` | `per_point` on each (keyframe, lidar, feature) reduced to 4 averaged points (quadrants about the cluster mean along its two main axes), as mlcc does |
| `plane_adjustment` | every feature's plane (n on `ceres::SphereManifold<3>` x offset d, one block) an unknown, one residual n . (T_W_B(j) T_B_Lk p) + d per point, poses and extrinsics on quaternion x R^3 product manifolds, Ceres LM with `SPARSE_SCHUR` (SuiteSparse) |

Plane adjustment eliminates the **planes** (Schur group 0): the plane blocks never share a
residual, so their part of the normal equations is block diagonal and inverts block by block, and
the reduced system is over the 6 (M + K - 2) pose and extrinsic parameters only (156 on the
sample sweep). Eliminating the poses would leave a system over all planes, larger and dense (every
two planes seen from one pose are coupled). Its planes start from the least-squares fit of each
feature's points at the start state. At its minimum over the planes the plane-adjustment cost
equals rigcal's eigenvalue cost (N lambda_min is the minimum of the summed squared point-to-plane
distances), so both must reach the same cost and extrinsics:
`tests/unit/test_bench_baselines.cpp` checks this (cost within 1e-6 relative), and that the
per-point J/H equal rigcal's closed form (per feature and for the whole rig, 1e-7).

**Scene.** The full suite runs on the **sample sweep** (`sample_data/config.yaml`, read with
`readCapture`, associated once with the voxel associator at the start state, the coarse round of
the default schedule: 2 m roots, gamma 1/16). `VoxelSettings::keep_point_indices` makes the
associator also return each observation's point indices, so the baselines get exactly the points
of rigcal's clusters (`AssociationPointIndicesReproduceItsClusters` checks the clusters from the
indices equal the associator's). Errors are per lidar against `sample_data/ground_truth.yaml`.
This is one association and one joint solve, not `rigcal calibrate` (which re-associates over
three rounds and runs poses / extrinsics / joint stages): the errors here measure the solvers on
a fixed, coarse association from a 3 deg start, not rigcal's end-to-end accuracy
(`docs/calibrate.md`). `--quick` runs the synthetic rig instead (under 45 s,
`tests/integration/test_bench_cli.cpp` times it).

**Timing.** One joint iteration = linearise + damped LDLT solve + one cost evaluation at the step
(Ceres: one `Solve` iteration on the prebuilt problem, including its per-solve preprocessing).
rigcal and each baseline are timed **alternately in the same process** (pair by pair) and the
speedup is the ratio of the medians of **thread CPU time** (`CLOCK_THREAD_CPUTIME_ID`): the machine
is shared with other builds, so wall time mostly measures the load. The per-point baseline's
full solve on the sample sweep is skipped when its per-iteration work (sum over features of N_f^2)
is over the budget: its J and H are rigcal's to 1e-7, so its LM path is rigcal's; its pair timing
(one iteration) is still measured.
"""

PROSE_COMPONENTS = """## Component micro-benchmarks (hand-run, not generated)

Kept from the earlier hand-written document: Google benchmarks of single components, with the
commands that produced them (not re-run by this script).

### Association (Google benchmark)

Voxel association of the sample sweep (car-roof-4 in the room, 24 stops, 931 571 points; the
sweep of `sample_data/`, regenerated in-process with its simulator settings), at the true state,
default settings. Command (Release build, 2-core machine shared with other builds while measured,
so CPU time is the reliable column):

```
build-vox/bin/bench_association --benchmark_min_time=2
```

| benchmark | real [ms] | CPU [ms] | points/s (CPU) | features |
|---|---|---|---|---|
| fresh, 1 thread, fine round (L = 1 m, 1/25) | 113 | 113 | 8.2 M | 1413 |
| fresh, 2 threads, fine round | 154 | 75 | - (machine loaded) | 1413 |
| fresh, 1 thread, coarse round (L = 2 m, 1/16) | 195 | 104 | 9.0 M | 889 |
| grid reused (state unchanged), 1 thread | 131 | 89 | 10.4 M | 1413 |
| grid reused, 2 threads | 142 | 47 | - (machine loaded) | 1413 |

The grid build is about 25 ms of the fresh 1-thread run; the rest is the cut (plane tests,
trimming, lidar-frame clusters and noise moments for every clustered point).

**Ratio against a k-d tree** (the work an ICP-based calibrator does per iteration):
`BM_KdTreeBuildAndQuery5` builds the FLANN k-d tree of `rigcal/search/nearest_neighbors.h` over the same
931 571 world points and queries the 5 nearest neighbours of each. Measured in one process with

```sh
build/bin/bench_association --benchmark_filter='Fresh/threads:1/round:1|KdTree'
```

| run | CPU time | points/s (CPU) |
|---|---|---|
| association, fresh grid, 1 thread, fine round | 161 ms | 5.8 M |
| k-d tree build + 5-NN of every point | 1 992 ms | 0.47 M |

Association is **12x** faster than one k-d-tree pass over the same points (CPU time; the machine
was at load average ~11 from parallel builds, so wall times, 1.9 s and 24 s, are not meaningful).

### Nearest neighbours (Google benchmark)

`NearestNeighbors` against PCL's `KdTreeFLANN::nearestKSearch` (the same FLANN index, queried
through FLANN's batch wrapper), in one process, on real data: the OpenCalib scene 0001 top lidar
(Pandar64, points beyond 2 m) as the tree and its left lidar, placed by the scene's shipped guess
(about 45 deg off), as the 8.6 k queries, as the static search's overlap fit asks them. Command
(2-core machine, idle; median of 3 repetitions):

```
build/bin/bench_nearest_neighbors --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
```

| query | rigcal CPU | PCL KdTreeFLANN CPU | ratio |
|---|---|---|---|
| k = 1 | 63.0 ms | 63.1 ms | 1.00 |
| k = 12 | 79.6 ms | 79.7 ms | 1.00 |
| nearest within 0.2 m (own tree, bounded search) | 2.27 ms | 63.1 ms (k = 1, gate checked after) | **0.036** |
| nearest within 1 m (own tree, bounded search) | 8.38 ms | 63.1 ms (k = 1, gate checked after) | **0.13** |

knn is FLANN's search either way, so it costs the same. `nearest` has its own tree (median
splits, 8 points per leaf, distances compared inline instead of through FLANN's virtual result
set), and a bounded search: a query far from the tree (most of a wrong candidate's points, and
the outliers of a right one) stops at the gate instead of searching for a neighbour the gate then
rejects. The overlap fit and the ICP correspondences ask for exactly that. Before the tree, a
gated query consults an empty-space grid built with the tree: over the points' box, cells of the
box's volume per 4 points, each holding the Chebyshev distance in cells to the nearest occupied cell
(two raster passes of the 26-neighbour chamfer, which is exact for that distance; Rosenfeld and
Pfaltz, J. ACM 13(4), 1966). A query in a cell D cells from every point lies more than D - 1 cells
from each, so when that exceeds the gate it has no answer and the tree is not searched. The answer
is unchanged. Most of the automatic initial guess's gated queries have none: the parts of a lidar's
scans that the base map does not see.

### Registration (Google benchmark)

FS3R against Umeyama/SVD (Eigen `JacobiSVD` of the 3x3) and Horn's 4x4 symmetric eigen-solver
(Eigen `SelfAdjointEigenSolver<Matrix4d>`), and the Cayley n-D solver against n-D Umeyama/SVD.
Command (Release flags `-O3 -DNDEBUG`, 2-core 2.6 GHz machine shared with other builds while
measured, load average ~6, so the CPU column is the reliable one):

```
build-reg/bin/bench_registration --benchmark_min_time=0.2
```

(The tables came from the same source compiled by hand with the same flags, because the shared
tree's pipeline target did not link at that moment; `bench_registration` uses core only. A later
spot check with `build-reg/bin/bench_registration` gave FS3R 192 ns / SVD 721 ns / Horn 778 ns per
solve (ratio 0.27) and, at n = 30, SVD 0.62 ms / Cayley one-shot 1.02 ms: under this load the n-D
ratios move by +-50 %, the 3-D solve ratio by a few per cent.)

**3-D, solve only** (rotation from a precomputed cross-covariance H; independent of N):

| solver | CPU per solve | ratio to SVD |
|---|---|---|
| FS3R (`fs3rRotation`, Algorithm 1 + 2 Newton steps) | 190 ns | **0.25** |
| Umeyama/SVD (`umeyamaRotation3`) | 745 ns | 1 |
| Horn 4x4 eigen (`hornRotation3`) | 800 ns | 1.07 |

**3-D, total** (weighted centroids + H + solve + translation), CPU time:

| N | FS3R | SVD | Horn | FS3R / SVD |
|---|---|---|---|---|
| 10 | 0.30 us | 0.85 us | 0.93 us | 0.35 |
| 100 | 1.33 us | 1.89 us | 1.96 us | 0.70 |
| 1 000 | 11.7 us | 11.6 us | 12.3 us | 1.0 |
| 10 000 | 114 us | 114 us | 116 us | 1.0 |
| 100 000 | 3.47 ms | 3.70 ms | 4.22 ms | 0.94 |

The paper claims FS3R takes 50-80 % of the SVD's time. On this machine the solve itself takes
**25 %** of the SVD's (better than claimed); in total the gain is 65 % at N = 10, 30 % at N = 100
and vanishes from N ~ 1000 on, where building H (O(N)) dominates both. Horn is 7 % slower than the
SVD, as the paper says of EIG.

**n-D, N = 1000 points**, total time of one registration (centroids, moments, solve), CPU:

| n | SVD | Cayley one-shot (eq. 15-17, Lyapunov solve) | Cayley refined (default, 4 steps) | Cayley one-shot, dense normal equations (eq. 15-16) |
|---|---|---|---|---|
| 3 | 19.0 us | 36.8 us (1.9x) | 135 us (7.1x) | 35.3 us (1.9x) |
| 6 | 35.9 us | 57.1 us (1.6x) | 215 us (6.0x) | 55.3 us (1.5x) |
| 10 | 65.8 us | 120 us (1.8x) | 458 us (7.0x) | 120 us (1.8x) |
| 20 | 240 us | 320 us (1.3x) | 1.48 ms (6.2x) | 784 us (3.3x) |
| 30 | 643 us | 707 us (1.1x) | 3.55 ms (5.5x) | 4.31 ms (6.7x) |

The paper claims the Cayley solver is faster than SVD below n ~ 100. **Refuted on this machine**:
with Eigen's SVD the one-shot Cayley solve is 1.1-1.9x slower for n = 3..30, the paper's dense
normal equations (O(n^6)) lose by 6.7x at n = 30, and the refined solver that actually reaches
the SVD's loss (docs/registration.md) is 5.5-7x slower. The O(n^3) Lyapunov form closes the gap
as n grows (1.1x at n = 30). What the Cayley solver offers over SVD is its closed-form covariance.
"""

PROSE_MISSING = """## Missing, and where the numbers are weak

- The per-point baseline's **full solve** on the sample sweep is skipped (about 70 s CPU per
  iteration, sum N_f^2 = 4.3e9; budget 2e9): its top-level `max_error_*_per_point` keys are absent
  in the full run's JSON (present in `--quick`). Its J/H equal rigcal's (unit test), so its errors
  would be rigcal's.
- Accuracy on the sample sweep is of one joint solve on one coarse association from the 3 deg start
  (errors of about 0.15 deg / 9 mm for rigcal and plane adjustment); `rigcal calibrate` with its
  three re-association rounds reaches 0.05 deg / 5 mm (tests/integration/test_calibrate_sample.cpp).
  The comparison is fair (every method the same association and start), not end-to-end.
- The Cramer-Rao test uses the simulator's plane_id association and isotropic noise of one sigma
  (see above), not the voxel association and the range/angle noise model.
- rigcal's joint iteration grows with the keyframes faster than plane adjustment's: its H per
  feature is dense over the feature's V observations (O(V^2) 6x6 blocks) and the pose system is
  solved densely, while Ceres eliminates the planes and keeps the pose system sparse; in the
  keyframe table the two come close at 160 keyframes.
- The N-flatness of rigcal's per-feature time takes the fastest of 5 repeats per N (the work per
  call is fixed); on a loaded machine (other calibrations running) the spread still reached 48 %,
  not monotone in N; with the machine otherwise idle it is 1-3 %.
- GICP-based calibration and the pipeline breakdown are the pipeline suite's (rendered below).
- Scaling runs against keyframes and features are on the synthetic scene with 10 points per
  cluster; the per-point / 4-point / plane-adjustment columns stop where their one iteration
  would exceed the budget (`scaling_max_pairs` 1e8 pair terms, `scaling_max_plane_points` 1e6).
"""

PROSE_CRB = """## Cramer-Rao bound

`tests/slow/test_cramer_rao.cpp` (label `slow`; `ctest --test-dir build -R CramerRao -V`): the
sample sweep's geometry (car-roof-4, room, 24 stop-and-go stops, 2 deg wobble, seed 2024) simulated
noise-free; each of 24 trials adds fresh isotropic Gaussian noise sigma = 0.02 m to every point of
every lidar, associates by the simulator's plane_id (34 plane features) and runs rigcal's joint BA
(no robust kernel) from one fixed start (extrinsics 3 deg / 0.1 m off, poses 0.5 deg / 5 cm).

**Why the Laplace information at the truth is the Fisher information.** Model: each measured point
is a true point on its plane plus isotropic Gaussian noise of variance sigma^2; unknowns are the
poses, extrinsics, planes and each point's position within its plane (nuisances). The
log-likelihood is -1/(2 sigma^2) sum_i r_i^2 (r_i the point-to-plane distance, the in-plane
nuisances drop out), so the Fisher information is (1/sigma^2) sum_i grad r_i grad r_i^T, and the
information of the poses and extrinsics with the planes unknown is its Schur complement over the
planes. The eigenvalue cost c = sum_f N_f lambda_min(A_f) is exactly min over the planes of
sum r_i^2 (BALM2 eq. 16-22), so its Hessian is the Schur complement of the Hessian of sum r_i^2
over the planes (envelope theorem); on the **noise-free** points at the truth every r_i = 0, the
second-order terms r_i grad^2 r_i vanish and that Hessian is 2 sum grad r_i grad r_i^T. Hence
the information-scaled Hessian H / (2 sigma^2) (`RigProblem::linearize` with information scaling) at the truth on noise-free points is the Fisher information,
and the bound of extrinsic k is the 6x6 marginal of its inverse (`marginalBlock`). Isotropic noise
of one sigma for every lidar is used because then the unweighted eigenvalue cost is the maximum
likelihood cost; the simulator's range/angle noise is not isotropic, and lidars of different sigma
sharing a feature would need per-point weights.

Measured (RMSE over the trials of the rotation and translation parts of
boxminus(truth, estimate), against sqrt of the trace of the bound's 3x3 blocks):

| lidar | RMSE rot [deg] | CRB rot [deg] | ratio | RMSE trans [mm] | CRB trans [mm] | ratio |
|---|---|---|---|---|---|---|
| left | 0.00251 | 0.00241 | 1.04 | 0.260 | 0.235 | 1.10 |
| right | 0.00224 | 0.00230 | 0.97 | 0.231 | 0.224 | 1.04 |
| rear | 0.00436 | 0.00437 | 1.00 | 0.450 | 0.441 | 1.02 |

The test requires ratio <= 1.25 for each; with 24 trials of a 3-dof error the RMSE itself scatters
by about 1 / sqrt(2 * 72) = 8 %, so the ratios are consistent with 1: rigcal is efficient here.
(24 trials, 10.7 s wall; these numbers are pasted from the test's output, not generated.)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rigcal", default="build/bin/rigcal")
    ap.add_argument("--quick", action="store_true", help="pass --quick to every suite")
    ap.add_argument("--json-dir", default="", help="also save each suite's JSON here")
    ap.add_argument("--from-json", default="", help="render saved <suite>.json files instead of running")
    ap.add_argument("--out", default="docs/benchmarks.md")
    args = ap.parse_args()

    results = {}
    for suite in SUITES:
        if args.from_json:
            path = os.path.join(args.from_json, suite + ".json")
            cmd = [args.rigcal, "bench", "--suite", suite, "--json"] + (["--quick"] if args.quick else [])
            if os.path.exists(path):
                with open(path) as f:
                    results[suite] = (cmd, json.load(f), None, None)
                continue
        print(f"running {suite} ...", file=sys.stderr)
        results[suite] = run_suite(args.rigcal, suite, args.quick)
        if args.json_dir and results[suite][1] is not None:
            os.makedirs(args.json_dir, exist_ok=True)
            with open(os.path.join(args.json_dir, suite + ".json"), "w") as f:
                json.dump(results[suite][1], f, indent=1)

    m = machine()
    doc = [PROSE_TOP]
    doc.append("## Machine and commands\n")
    mem = f"{m['memory_gb']:.0f} GB" if m["memory_gb"] else "?"
    load = f", load average {m['load']:.1f} when generated (shared with other builds)" if m.get("load") else ""
    doc.append(f"- CPU: {m['model']}, {m['cores']} logical cores, {mem} memory{load}")
    doc.append(f"- generated {datetime.date.today().isoformat()} by `python3 scripts/gen-benchmarks.py"
               f"{' --quick' if args.quick else ''}` from the repository root; per suite:")
    for suite in SUITES:
        cmd, j, err, wall = results[suite]
        state = "ok" if j is not None else f"**skipped** ({err})"
        w = f", {wall:.0f} s wall" if wall else ""
        doc.append(f"  - `{' '.join(cmd)}`: {state}{w}")
    doc.append("")
    doc.append(PROSE_SOLVER)
    cmd, j, err, _ = results["solver"]
    doc.append("### Measured\n")
    doc.append(render_solver(j) if j is not None else f"Not run: {err}.")
    doc.append("")
    doc.append(PROSE_CRB)
    doc.append(PROSE_MISSING)
    for suite in SUITES[1:]:
        cmd, j, err, _ = results[suite]
        doc.append(f"## {suite.capitalize()} suite\n")
        doc.append(render_generic(j) if j is not None else
                   f"Pending: `rigcal bench --suite {suite}` did not produce output ({err}).")
        doc.append("")
    doc.append(PROSE_COMPONENTS)
    with open(args.out, "w") as f:
        f.write("\n".join(doc).rstrip() + "\n")
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
