data: sweep/
base_lidar: top
lidars:
  top:
    noise: {range_sigma_m: 0.015, angle_sigma_deg: 0.02}
  left:
    initial_extrinsic: {translation_m: [0.189210046634, 0.802409777461, -0.396173377527], rpy_deg: [0.160251965984, 29.3582583848, 88.1494043385]}
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.03}
  right:
    initial_extrinsic: {translation_m: [0.109354399662, -0.828620789303, -0.331051981565], rpy_deg: [-4.0313400817, 31.4756506409, -92.3623635324]}
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.03}
  rear:
    initial_extrinsic: {translation_m: [-1.50749089322, 0.0121745897812, -0.496637931591], rpy_deg: [1.32373154025, 12.1629282974, 179.750391059]}
    noise: {range_sigma_m: 0.02, angle_sigma_deg: 0.02}
capture: {mode: sweep}
