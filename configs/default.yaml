# rigcal calibration config: every key with its unit and default.
# Keys not written keep the default shown here; unknown keys and wrong types are errors
# ("config.yaml:12: lidars.left.initial_extrinsc: unknown key (did you mean 'initial_extrinsic'?)").
# Units: metres, degrees (human-facing angles), seconds. Reference: docs/config.md.

# The recording (required): a sweep directory (one folder per lidar, one scan per file named
# <stamp_ns>.pcd|.ply|.bin, optional poses.txt), or a ROS bag (.mcap, .db3, .bag, a rosbag2 folder) or
# a list of bags of one recording, each lidar then naming its `topic`. Relative to this file's folder.
data: sweep/

# Initial base poses T_W_B as a TUM file; "" (default) = the sweep directory's poses.txt if present.
poses: ""

# Name of the base lidar (required): the frame B every extrinsic T_B_L is expressed in.
base_lidar: top

# One entry per lidar (required, at least one); the name is its folder in `data`.
lidars:
  top:
    # T_base_lidar initial guess: {translation_m: [x, y, z] (m), rpy_deg: [roll, pitch, yaw] (deg,
    # intrinsic Z-Y-X, R = Rz(yaw) Ry(pitch) Rx(roll))}, or `auto` to estimate it (hand-eye / global
    # search). Default: auto. The base lidar's is the identity and may be omitted.
    initial_extrinsic: {translation_m: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    # Point noise: range_sigma_m (m, > 0) along the ray and angle_sigma_deg (deg, >= 0) across it;
    # `auto` (default) estimates it from the residuals. Values when given without a key:
    # range_sigma_m 0.02, angle_sigma_deg 0.05.
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.05}
    # Points nearer than min_range_m (m, default 0.3: rig self-hits) or farther than max_range_m
    # (m, default 200) are dropped.
    min_range_m: 0.3
    max_range_m: 200.0
    # The lidar's PointCloud2 / livox CustomMsg topic when `data` is a ROS bag ("" default; required
    # then, and an error with a sweep directory).
    topic: ""
  left:
    initial_extrinsic: {translation_m: [0.0, 0.6, -0.35], rpy_deg: [0.0, 0.0, 90.0]}
  right:
    initial_extrinsic: auto
    noise: auto

capture:
  # sweep (default): the rig moves through a rotation, many keyframes; static: one keyframe,
  # overlapping lidars.
  mode: sweep
  # Per-point time field: "" (default) = the first of t, time, timestamp, offset_time present;
  # "none" = ignore per-point time (no deskew); any other name = that field (an error when absent).
  time_field: ""
  # Unit of the time field: s (default), ms, us or ns.
  time_unit: s
  # auto (default): times whose median exceeds 1e6 s are absolute, else relative to the scan stamp;
  # relative; absolute (the file-name stamp is subtracted).
  time_reference: auto
  # A scan with fewer valid points (after NaN/zero/range filtering) is an input error (points,
  # default 100).
  min_valid_points: 100

keyframes:
  # A new base-lidar keyframe after angle_deg of rotation (deg, default 10) or distance_m of travel
  # (m, default 0.5) since the last one.
  angle_deg: 10.0
  distance_m: 0.5
  # Stop-and-go capture (default false): one keyframe per stop; scans while moving are skipped.
  stop_and_go: false
  # Consecutive scans closer than still_angle_deg (deg, default 0.2) and still_distance_m (m,
  # default 0.02) belong to one stop.
  still_angle_deg: 0.2
  still_distance_m: 0.02
  # One continuous recording of a stop-and-go rotation (scans keep coming while the rig moves
  # between stops): detect the stops and integrate each lidar's scans over every stop into one
  # static keyframe (docs/input-formats.md "Stop detection"). Off (default): every scan as recorded.
  stop_detection:
    enabled: false
    # What tells still from moving: auto (default; the given base poses when there are any, else
    # the base lidar), poses, or lidar (scan-to-scan registration of consecutive base scans).
    motion: auto
    # Consecutive base scans are still when the base moved less than still_angle_deg (deg, default
    # 0.05) and still_distance_m (m, default 0.005) between them.
    still_angle_deg: 0.05
    still_distance_m: 0.005
    # A base scan still with both neighbours is in a stop; a stop has at least min_scans of them
    # (scans, default 3).
    min_scans: 3
    # Scans integrated per lidar and stop, the middle ones (scans, default 1; 0 = all). The
    # covariance counts every integrated point as independent, which repeated scans from one still
    # pose are not, so n > 1 makes it about n times too confident; n > 1 is for rosette lidars that
    # fill their field over time.
    max_scans: 1
    # motion lidar: voxel of the downsampled base scans that are registered (m, default 0.25).
    voxel_m: 0.25

# Staged bundle adjustment (ScheduleSettings): `rounds` association rounds, each running `stages`
# in order with re-association before every stage.
solver:
  # Association rounds (default 3); round r uses association.schedule's round r (the last one
  # repeats).
  rounds: 3
  # Stages of every round, in order (default [poses, extrinsics, joint]): poses = base poses from
  # base-lidar features, extrinsics = extrinsics with the poses fixed, joint = both.
  stages: [poses, extrinsics, joint]
  # Levenberg-Marquardt of every stage (LmSettings, BALM2 Algorithm 1).
  lm:
    # Solves per stage, accepted or not (iterations, default 30).
    max_iterations: 30
    # Damping u at the start (-, default 0.01); the solve stops when u exceeds max_damping (-,
    # default 1e16): no descent found.
    initial_damping: 0.01
    # identity: H + u I; diagonal (default): H + u max(|diag(H)|, diagonal_floor) (-, default 1e-6).
    damping: diagonal
    diagonal_floor: 1.0e-6
    max_damping: 1.0e+16
    # Stop when every block's rotation step is below step_tolerance_rad (rad, default 1e-6) and its
    # translation step below step_tolerance_m (m, default 1e-6), or when the relative cost change
    # of an accepted step is below relative_cost_tolerance (-, default 1e-8).
    step_tolerance_rad: 1.0e-6
    step_tolerance_m: 1.0e-6
    relative_cost_tolerance: 1.0e-8
  # Robust feature weights on a feature's RMS thickness against its noise sigma (RobustSettings):
  # kernel none | huber (default) | cauchy; scale: the kernel threshold in noise sigmas (-, default 3).
  robust:
    kernel: huber
    scale: 3.0
  # The poses stage moves only the keyframes the base lidar pins within these conditional 1-sigma
  # limits (deg, default 0.1; m, default 0.01).
  pose_stage_max_stddev_deg: 0.1
  pose_stage_max_stddev_m: 0.01

# Adaptive voxel association (VoxelSettings; BALM2 Sec. VII-A). Eigenvalues of a voxel's scatter
# lambda_1 >= lambda_2 >= lambda_3.
association:
  # Root voxel edge L (m, default 1) and plane test lambda_3 / lambda_2 < plane_threshold (-, default
  # 0.04); both are replaced per round by `schedule` when it is not empty.
  root_voxel_size_m: 1.0
  plane_threshold: 0.04
  # A root voxel is split at most max_depth times (-, default 3, 0..16).
  max_depth: 3
  # Not a plane but a line when lambda_2 / lambda_1 < line_floor (-, default 0.01).
  line_floor: 0.01
  # Points farther from a plane than outlier_sigma RMS thicknesses are dropped and the plane refitted,
  # at most outlier_iterations times (-, default 3, 0 = off; -, default 8).
  outlier_sigma: 3.0
  outlier_iterations: 8
  # Fewest points for a feature test (points, default 20) and fewest distinct (keyframe, lidar)
  # scans observing a feature (scans, default 2).
  min_points: 20
  min_scans: 2
  # Also use line-like voxels as edge features (default false).
  edge_features: false
  # A scan keeps its place in the voxel grid between rounds while none of its points moved more
  # than this (m, default 0.01).
  grid_reuse_tolerance_m: 0.01
  # Coarse-to-fine rounds: round r uses entry min(r, size - 1); [] = no overrides. Default: 2 m roots
  # at gamma 1/16, then 1 m roots at 1/25.
  schedule:
    - {root_voxel_size_m: 2.0, plane_threshold: 0.0625}
    - {root_voxel_size_m: 1.0, plane_threshold: 0.04}

# Automatic initial extrinsics for lidars with `initial_extrinsic: auto` and static captures
# (InitialGuessSettings; docs/initial-guess.md).
initial_guess:
  # Per-lidar odometry for the hand-eye motions.
  odometry:
    # Scan-to-map ICP odometry (OdometrySettings).
    icp:
      # ICP (IcpSettings): method point_to_point (FS3R per iteration) | point_to_plane (target normals
      # by PCA); kernel none | huber | trimmed; max_iterations [iterations];
      # max_correspondence_distance_m (m): the gate on |q - T p|, which shrinks per iteration to
      # max(min_correspondence_distance_m (m), gate_rmse_factor [-] x the previous rmse) (factor 0: no
      # shrinking); huber_delta_m (m): Huber threshold; trimmed_fraction [-]: share kept by trimmed;
      # normal_neighbors [points]: k of the normal PCA; source_voxel_m (m): source downsampling, 0 off;
      # stop when an update rotates less than convergence_rotation_rad (rad) and translates less than
      # convergence_translation_m (m); fewer than min_correspondences gated pairs is a failure.
      # Defaults: point_to_plane, huber, 50, 1.0, 3, 0.1, 0.05, 0.9, 12, 0.1, 1e-7, 1e-7, 10.
      method: point_to_plane
      kernel: huber
      max_iterations: 50
      max_correspondence_distance_m: 1.0
      gate_rmse_factor: 3.0
      min_correspondence_distance_m: 0.1
      huber_delta_m: 0.05
      trimmed_fraction: 0.9
      normal_neighbors: 12
      source_voxel_m: 0.1
      convergence_rotation_rad: 1.0e-7
      convergence_translation_m: 1.0e-7
      min_correspondences: 10
    # Voxel of the accumulated map (m, default 0.1).
    map_voxel_m: 0.1
    # A step whose rotation angle differs from the expected one by more than this is a wrong ICP
    # minimum and the extra candidates are tried (deg, default 1.5).
    step_angle_tolerance_deg: 1.5
    # A step registering less than this share of the downsampled scan fails ([-], default 0).
    min_inlier_share: 0.0
    # Candidates first run candidate_iterations ICP iterations on a coarse subsample (default 8); the
    # best candidates_refined (default 4) get the full ICP.
    candidate_iterations: 8
    candidates_refined: 4
  # Hand-eye solve (HandEyeSettings).
  hand_eye:
    # Pairs with a base rotation below min_pair_rotation_deg (deg, default 3) or above
    # max_pair_rotation_deg (deg, default 120) are not used; at most max_pairs (default 400) kept.
    min_pair_rotation_deg: 3.0
    max_pair_rotation_deg: 120.0
    max_pairs: 400
    # eps of the SE(3) -> SO(4) map is this divided by the largest motion translation (-, default 0.05).
    eps_times_translation: 0.05
    # Huber thresholds of the rotation (deg, default 0.5) and translation (m, default 0.02) residuals.
    huber_rotation_deg: 0.5
    huber_translation_m: 0.02
    # Ceres iterations (iterations, default 100).
    max_iterations: 100
    # Rotation axes closer than this to one line (smallest / largest eigenvalue of sum a a^T) are
    # reported as degenerate (-, default 1e-4).
    min_axis_spread: 1.0e-4
  # Overlap ICP: up to overlap_keyframes (scans, default 12) keyframe scans of the lidar registered
  # to the base map (voxel base_map_voxel_m, m, default 0.1) with overlap_icp.
  overlap_keyframes: 12
  overlap_icp:
    # ICP (IcpSettings): method point_to_point (FS3R per iteration) | point_to_plane (target normals
    # by PCA); kernel none | huber | trimmed; max_iterations [iterations];
    # max_correspondence_distance_m (m): the gate on |q - T p|, which shrinks per iteration to
    # max(min_correspondence_distance_m (m), gate_rmse_factor [-] x the previous rmse) (factor 0: no
    # shrinking); huber_delta_m (m): Huber threshold; trimmed_fraction [-]: share kept by trimmed;
    # normal_neighbors [points]: k of the normal PCA; source_voxel_m (m): source downsampling, 0 off;
    # stop when an update rotates less than convergence_rotation_rad (rad) and translates less than
    # convergence_translation_m (m); fewer than min_correspondences gated pairs is a failure.
    # Defaults: point_to_plane, huber, 40, 0.5, 3, 0.1, 0.05, 0.9, 12, 0.1, 1e-7, 1e-7, 10.
    method: point_to_plane
    kernel: huber
    max_iterations: 40
    max_correspondence_distance_m: 0.5
    gate_rmse_factor: 3.0
    min_correspondence_distance_m: 0.1
    huber_delta_m: 0.05
    trimmed_fraction: 0.9
    normal_neighbors: 12
    source_voxel_m: 0.1
    convergence_rotation_rad: 1.0e-7
    convergence_translation_m: 1.0e-7
    min_correspondences: 10
  base_map_voxel_m: 0.1
  # Sweep captures: candidates about the sweep axis every axis_search_step_deg (deg, default 10).
  axis_search_step_deg: 10.0
  # The circle is not scored when the hand-eye did not slip and every circle candidate at least one
  # step from it leaves this many times its translation residual ([-], default 3; 0 always scores).
  axis_search_skip_ratio: 3.0
  # Largest lever arm expected on a rig (m, default 4): longer hand-eye translations are replaced
  # by zero.
  max_rig_extent_m: 4.0
  # A hand-eye rotation residual above max_hand_eye_rotation_rms_deg (deg, default 1) starts the
  # normal-matching search over SO(3): grid step normal_search_step_deg (deg, default 8), normals of
  # normal_search_keyframes scans (default 6), direction cells of normal_search_cell_deg (deg,
  # default 3), the best normal_search_candidates (default 40) at least
  # normal_search_separation_deg apart (deg, default 15).
  max_hand_eye_rotation_rms_deg: 1.0
  normal_search_step_deg: 8.0
  normal_search_keyframes: 6
  normal_search_cell_deg: 3.0
  normal_search_candidates: 40
  normal_search_separation_deg: 15.0
  # A final overlap ICP moving the search winner by more than overlap_max_rotation_deg (deg,
  # default 10) or overlap_max_translation_m (m, default 0.5) is discarded.
  overlap_max_rotation_deg: 10.0
  overlap_max_translation_m: 0.5
  # Static search: rotations on a grid of static_search_step_deg (deg, default 5) within
  # static_search_radius_deg (deg, default 60) of the given guess (180 without one), scored by the
  # agreement of their surface normals with the base scan's; the static_search_candidates best
  # (default 24) go on to the overlap fits, and after the coarse fit only those within
  # static_fine_share_margin (default 0.05) of the best inlier share get the fine fit (in the
  # sweep search too).
  static_search_radius_deg: 60.0
  static_search_step_deg: 5.0
  static_search_candidates: 24
  static_fine_share_margin: 0.05
  # Candidate searches: ICP iterations per candidate (default 8), candidates refined (default 5),
  # inlier distance of the candidate score (m, default 0.3).
  static_candidate_iterations: 8
  static_refine_candidates: 5
  static_score_distance_m: 0.3

# Initial base trajectory when the sweep directory has no poses.txt (RigOdometrySettings).
trajectory:
  # Scan-to-map odometry of the base and of the merged rig scans.
  odometry:
    # Scan-to-map ICP odometry (OdometrySettings).
    icp:
      # ICP (IcpSettings): method point_to_point (FS3R per iteration) | point_to_plane (target normals
      # by PCA); kernel none | huber | trimmed; max_iterations [iterations];
      # max_correspondence_distance_m (m): the gate on |q - T p|, which shrinks per iteration to
      # max(min_correspondence_distance_m (m), gate_rmse_factor [-] x the previous rmse) (factor 0: no
      # shrinking); huber_delta_m (m): Huber threshold; trimmed_fraction [-]: share kept by trimmed;
      # normal_neighbors [points]: k of the normal PCA; source_voxel_m (m): source downsampling, 0 off;
      # stop when an update rotates less than convergence_rotation_rad (rad) and translates less than
      # convergence_translation_m (m); fewer than min_correspondences gated pairs is a failure.
      # Defaults: point_to_plane, huber, 50, 1.0, 3, 0.1, 0.05, 0.9, 12, 0.1, 1e-7, 1e-7, 10.
      method: point_to_plane
      kernel: huber
      max_iterations: 50
      max_correspondence_distance_m: 1.0
      gate_rmse_factor: 3.0
      min_correspondence_distance_m: 0.1
      huber_delta_m: 0.05
      trimmed_fraction: 0.9
      normal_neighbors: 12
      source_voxel_m: 0.1
      convergence_rotation_rad: 1.0e-7
      convergence_translation_m: 1.0e-7
      min_correspondences: 10
    # Voxel of the accumulated map (m, default 0.1).
    map_voxel_m: 0.1
    # A step whose rotation angle differs from the expected one by more than this is a wrong ICP
    # minimum and the extra candidates are tried (deg, default 1.5).
    step_angle_tolerance_deg: 1.5
    # A step registering less than this share of the downsampled scan fails ([-], default 0).
    min_inlier_share: 0.0
    # Candidates first run candidate_iterations ICP iterations on a coarse subsample (default 8); the
    # best candidates_refined (default 4) get the full ICP.
    candidate_iterations: 8
    candidates_refined: 4
  # A base-only step registering less than min_base_inlier_share of its points (-, default 0.5)
  # rejects the base odometry and the rig odometry runs; that fails on a step below
  # min_rig_inlier_share (-, default 0.3).
  min_base_inlier_share: 0.5
  min_rig_inlier_share: 0.3
  # Yaw candidates about the base z axis tried where the prediction registers less than half of a
  # scan (deg, default every 5 deg in [-120, 120] but 0).
  search_yaw_deg: [-120, -115, -110, -105, -100, -95, -90, -85, -80, -75, -70, -65, -60, -55, -50, -45,
                   -40, -35, -30, -25, -20, -15, -10, -5, 5, 10, 15, 20, 25, 30, 35, 40,
                   45, 50, 55, 60, 65, 70, 75, 80, 85, 90, 95, 100, 105, 110, 115, 120]
  # +1 / -1: only yaw candidates of that sign; 0 (default): both (set from the base-only run).
  turn_direction: 0
  # Another lidar's scan joins a base scan when their stamps differ by at most this (s, default 0.5)
  # and by at most half the smallest base scan spacing.
  max_pair_dt_s: 0.5
  # Keyframe-only trajectory (scans, default 10): both odometries register about one scan per
  # keyframe spacing (keyframes.angle_deg / distance_m by the constant-velocity prediction), at
  # most this many scans apart, and interpolate the poses of the scans between on SE(3); a
  # strided step the prediction does not explain is retried on the next scan. 1 registers every
  # scan; stop-and-go keyframes always do.
  max_scan_stride: 10

# Limits of a trustworthy extrinsic (CovarianceSettings): a 1-sigma above either makes the lidar
# degenerate (deg, default 0.1; m, default 0.01); eigenvalues of the limit-scaled information below
# relative_eigen_floor (-, default 1e-5) times the largest are unobservable directions.
covariance:
  max_stddev_rotation_deg: 0.1
  max_stddev_translation_m: 0.01
  relative_eigen_floor: 1.0e-5

# The covariance terms measured on the capture (UncertaintySettings; docs/algorithms.md
# "Reported covariance"); the reported covariance covers them all and the covariance limits above
# apply to it.
uncertainty:
  # Measure the covariance terms beyond point noise on the capture (default true; docs/algorithms.md
  # "Reported covariance"); false reports the point-noise covering alone.
  enabled: true
  # Jackknife: contiguous blocks of keyframes left out in turn (a static capture: sectors of the
  # scene by azimuth; default 6; 0 = off).
  jackknife_blocks: 6
  # Association spread: the voxel grid shifted by these fractions of the finest root voxel (default
  # [0.5]; along x, y, z alone and the diagonal) and the root voxel scaled by these factors (default
  # [0.75, 1.5]).
  grid_shifts: [0.5]
  root_size_factors: [0.75, 1.5]
  # Consider term: 1-sigma of errors common to every beam of a lidar: range offset (m, default
  # 0.005), range scale (default 0.0003), elevation and azimuth offset (deg, default 0.01 each);
  # 0 leaves one out.
  consider_range_offset_m: 0.005
  consider_range_scale: 0.0003
  consider_elevation_deg: 0.01
  consider_azimuth_deg: 0.01
  # LM iterations of the warm-started reference re-solve the terms start from (default 8).
  resolve_iterations: 8

# What `rigcal check` requires of a capture (calibrate does not read this section).
check:
  # Sweep captures: least rotation of the base trajectory about some axis (deg, default 180, a
  # turntable half-turn); `rigcal check --min-rotation-deg` overrides it. Static captures: unused.
  min_rotation_deg: 180
  # Plane features each non-base lidar must share with the base lidar (default 20).
  min_covisible_features: 20
  # Plane features each lidar must see (default 20).
  min_planes: 20

# Worker threads (default 0 = all hardware threads).
threads: 0
