# found by fuzzing: t_r + t_d of 1 ns implies a 1e9 Hz frame rate, which the writer states and
# the reader then rejects
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [500, 500, 320, 240]
  distortion: []
rolling_shutter:
  readout_time_s: 0
  inter_frame_delay_s: 1e-9
