cam0:
  camera_model: pinhole
  intrinsics: [350.0, 352.0, 320.0, 240.0]
  distortion_model: fov
  distortion_coeffs: [0.9]
  resolution: [640, 480]
