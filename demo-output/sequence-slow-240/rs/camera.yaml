# rsslam camera calibration
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [500, 500, 319.5, 239.5]   # pixels; (0,0) is the centre of the first pixel
  distortion: []
rolling_shutter:
  readout_time_s: 0.03
  inter_frame_delay_s: 0.00333333333
  row_order: top_to_bottom
