data: ../data
base_lidar: a
lidars:
  a: {min_range_m: 0.5, max_range_m: 100}
  b:
    noise: {range_sigma_m: 0.03, angle_sigma_deg: 0.1}
capture: {mode: static, time_field: offset_time, time_unit: ns, time_reference: relative, min_valid_points: 10}
keyframes: {angle_deg: 5, distance_m: 0.2, stop_and_go: true}
threads: 2
