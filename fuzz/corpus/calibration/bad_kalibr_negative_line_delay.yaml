cam0:
  camera_model: pinhole
  intrinsics: [450.0, 450.0, 320.0, 240.0]
  distortion_model: radtan
  distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
  resolution: [640, 480]
  line_delay: -1.0e-05
