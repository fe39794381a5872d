# rsslam camera calibration
camera:
  model: pinhole            # pinhole | radtan | fov | equidistant
  width: 640
  height: 480
  intrinsics: [500, 500, 319.5, 239.5]   # pixels; (0,0) is the centre of the first pixel
  distortion: []            # radtan [k1,k2,p1,p2(,k3)]; fov [omega]; equidistant [k1,k2,k3,k4]
