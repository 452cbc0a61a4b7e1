# rigcal calibration config: every key with its unit and default.
# Keys not written keep the default shown here; unknown keys and wrong types are errors
# ("config.yaml:12: lidars.left.initial_extrinsc: unknown key (did you mean 'initial_extrinsic'?)").
# Units: metres, degrees (human-facing angles), seconds. Reference: docs/config.md.

# Sweep directory (required): one folder per lidar, one scan per file named <stamp_ns>.pcd|.ply|.bin,
# optional poses.txt (TUM). A relative path is relative to this file's folder.
data: sweep/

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

uncertainty:
  # Measure the covariance terms beyond point noise on the capture (default true; docs/algorithms.md
  # "Reported covariance"); false reports the point-noise covering alone.
  enabled: true
  # Jackknife: contiguous blocks of keyframes left out in turn (a static capture: sectors of the
  # scene by azimuth; default 6; 0 = off).
  jackknife_blocks: 6
  # Association spread: the voxel grid shifted by these fractions of the finest root voxel (default
  # [0.5]) and the root voxel scaled by these factors (default [0.75, 1.5]).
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
  # A lidar is `ok` only when every 1-sigma of its reported covariance is within these limits
  # (deg, default 0.1; m, default 0.01).
  max_stddev_rotation_deg: 0.1
  max_stddev_translation_m: 0.01

# Worker threads (default 0 = all hardware threads).
threads: 0
