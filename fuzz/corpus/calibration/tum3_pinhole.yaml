# rsslam camera calibration
# TUM RGB-D "freiburg3" colour camera (fx=535.4 fy=539.2 cx=320.1 cy=247.6, no distortion).
# The Kinect RGB sensor is rolling shutter; its readout time is not published, so no
# rolling_shutter block: pass --readout to try a value.
camera:
  model: pinhole
  width: 640
  height: 480
  intrinsics: [535.4, 539.2, 320.1, 247.6]
  distortion: []
