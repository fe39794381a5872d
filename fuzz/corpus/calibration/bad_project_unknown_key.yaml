# rsslam camera calibration
camera:
  model: radtan            # pinhole | radtan | fov | equidistant
  widht: 752
  height: 480
  intrinsics: [458.654, 457.296, 367.215, 248.375]   # pixels; (0,0) is the centre of the first pixel
  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
rolling_shutter:            # optional block; absent = global shutter
  readout_time_s: 0.030     # whole-frame readout t_r
  frame_rate_hz: 30
  row_order: top_to_bottom  # or bottom_to_top
