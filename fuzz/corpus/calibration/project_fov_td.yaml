# rsslam camera calibration
camera:
  model: fov
  width: 640
  height: 480
  intrinsics: [350, 352, 320, 240]
  distortion: [0.9]
rolling_shutter:
  readout_time_s: 0.030
  inter_frame_delay_s: 0.0033
  row_order: bottom_to_top
