rsslam_module(tracking
  SOURCES depth_pyramid.cc tracking_reference.cc tracking_frame.cc se3_tracker.cc tracking_recovery.cc
  PUBLIC_DEPS rsslam_map rsslam_image rsslam_camera rsslam_geometry rsslam_util)
rsslam_test(se3_tracker_test SOURCES se3_tracker_test.cc LIBS rsslam_tracking)
