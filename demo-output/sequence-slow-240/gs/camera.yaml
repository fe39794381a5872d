# rsslam camera calibration
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [500, 500, 319.5, 239.5]   # pixels; (0,0) is the centre of the first pixel
  distortion: []
