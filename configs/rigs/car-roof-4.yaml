# car-roof-4: a car roof rig with a 32-channel top lidar (the base), two 16-channel side lidars
# tilted 30-32 deg down to the sides, and an AVIA-like rosette looking backwards and down.
# Extrinsics are T_base_lidar (points of the lidar into the base frame); rpy_deg is intrinsic
# Z-Y-X, R = Rz(yaw) Ry(pitch) Rx(roll). Resolutions are decimated from the real units
# (HDL-32E 0.16 deg, VLP-16 0.2 deg, AVIA 240 kHz) so a 24-stop sweep stays small.
# Same as sim::builtinRig("car-roof-4") (tests/unit/test_sim_rig_yaml.cpp checks it).
name: car-roof-4
base_lidar: top
lidars:
  top:
    type: spinning
    channels: 32
    vertical_fov_deg: [-30.67, 10.67]
    azimuth_resolution_deg: 0.6
    scan_period_s: 0.1
    min_range_m: 0.5
    max_range_m: 100.0
    noise: {range_sigma_m: 0.015, angle_sigma_deg: 0.02, dropout: 0.02}
    extrinsic: {translation_m: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    clock_offset_s: 0.0
  left:
    type: spinning
    channels: 16
    vertical_fov_deg: [-15.0, 15.0]
    azimuth_resolution_deg: 0.8
    scan_period_s: 0.1
    min_range_m: 0.5
    max_range_m: 100.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.03, dropout: 0.02}
    extrinsic: {translation_m: [0.25, 0.78, -0.32], rpy_deg: [1.5, 32.0, 88.0]}
    clock_offset_s: 0.013
  right:
    type: spinning
    channels: 16
    vertical_fov_deg: [-15.0, 15.0]
    azimuth_resolution_deg: 0.8
    scan_period_s: 0.1
    min_range_m: 0.5
    max_range_m: 100.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.03, dropout: 0.02}
    extrinsic: {translation_m: [0.20, -0.80, -0.30], rpy_deg: [-1.0, 30.0, -91.0]}
    clock_offset_s: 0.027
  rear:
    type: rosette
    fov_shape: rectangular
    fov_h_deg: 70.4
    fov_v_deg: 77.2
    point_rate_hz: 60000
    prism_rate_hz: 76.3
    prism_ratio: -0.6180339887
    scan_period_s: 0.1
    min_range_m: 1.0
    max_range_m: 190.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.02, dropout: 0.02}
    extrinsic: {translation_m: [-1.60, 0.05, -0.50], rpy_deg: [0.5, 15.0, 179.0]}
    clock_offset_s: 0.041
