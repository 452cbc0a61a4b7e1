data: sweep/
base_lidar: top
lidars:
  top: {}
  left:
    initial_extrinsic: {translation_m: [0.0, 0.6, -0.35], rpy_deg: [0.0, 0.0, 90.0]}
  right:
    initial_extrinsic: auto
capture: {mode: sweep}
