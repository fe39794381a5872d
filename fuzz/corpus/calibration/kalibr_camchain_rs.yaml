cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [0.0034823894, 0.00071503484, -0.0020532361, 0.00020293673]
  distortion_model: equidistant
  intrinsics: [300.0, 301.5, 255.5, 256.25]
  resolution: [512, 512]
  line_delay: 2.9e-05
  rostopic: /cam0/image_raw
  T_cam_imu:
  - [0.0, -1.0, 0.0, 0.05]
  - [1.0, 0.0, 0.0, -0.02]
  - [0.0, 0.0, 1.0, 0.01]
  - [0.0, 0.0, 0.0, 1.0]
  timeshift_cam_imu: 0.001
cam1:
  camera_model: pinhole
  distortion_coeffs: [0.1, 0.0, 0.0, 0.0]
  distortion_model: equidistant
  intrinsics: [200.0, 200.0, 255.5, 255.5]
  resolution: [512, 512]
