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

# Worker threads (default 0 = all hardware threads).
threads: 0
