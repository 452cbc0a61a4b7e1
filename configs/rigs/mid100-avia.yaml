# mid100-avia: the multi-lidar rig of the BALM2 paper's application: a MID-100 (three MID-40
# units of 38.4 deg circular field, 30.4 deg apart in yaw, so neighbours overlap by ~8 deg) plus
# an AVIA (70.4 x 77.2 deg) looking left, which overlaps mid_left only (not mid_center or
# mid_right). Base: the middle unit. Extrinsics are T_base_lidar, rpy_deg intrinsic Z-Y-X.
# Same as sim::builtinRig("mid100-avia") (tests/unit/test_sim_rig_yaml.cpp checks it).
name: mid100-avia
base_lidar: mid_center
lidars:
  mid_center:
    type: rosette
    fov_shape: circular
    fov_h_deg: 38.4
    point_rate_hz: 100000
    scan_period_s: 0.1
    min_range_m: 1.0
    max_range_m: 260.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.05, dropout: 0.0}
    extrinsic: {translation_m: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    clock_offset_s: 0.0
  mid_left:
    type: rosette
    fov_shape: circular
    fov_h_deg: 38.4
    point_rate_hz: 100000
    scan_period_s: 0.1
    min_range_m: 1.0
    max_range_m: 260.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.05, dropout: 0.0}
    extrinsic: {translation_m: [0.02, 0.06, 0.0], rpy_deg: [0.3, -0.4, 30.4]}
    clock_offset_s: 0.021
  mid_right:
    type: rosette
    fov_shape: circular
    fov_h_deg: 38.4
    point_rate_hz: 100000
    scan_period_s: 0.1
    min_range_m: 1.0
    max_range_m: 260.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.05, dropout: 0.0}
    extrinsic: {translation_m: [0.02, -0.06, 0.01], rpy_deg: [-0.2, 0.5, -30.4]}
    clock_offset_s: 0.047
  avia:
    type: rosette
    fov_shape: rectangular
    fov_h_deg: 70.4
    fov_v_deg: 77.2
    point_rate_hz: 240000
    scan_period_s: 0.1
    min_range_m: 1.0
    max_range_m: 190.0
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.05, dropout: 0.0}
    extrinsic: {translation_m: [-0.10, 0.20, 0.12], rpy_deg: [1.0, 2.0, 72.0]}
    clock_offset_s: 0.063
