rsslam_module(tracking
  SOURCES tracker_options.cc depth_pyramid.cc tracking_reference.cc tracking_frame.cc se3_tracker.cc tracking_recovery.cc sim3_tracker.cc rs_se3_tracker.cc
  PUBLIC_DEPS rsslam_map rsslam_image rsslam_camera rsslam_geometry rsslam_util)
rsslam_test(se3_tracker_test SOURCES se3_tracker_test.cc se3_test_support.cc LIBS rsslam_tracking rsslam_sim)
rsslam_test(se3_tracker_basin_test SOURCES se3_tracker_basin_test.cc se3_test_support.cc
  LIBS rsslam_tracking rsslam_sim LABELS e2e)
rsslam_test(tracking_jacobian_test SOURCES tracking_jacobian_test.cc LIBS rsslam_tracking rsslam_sim)
rsslam_test(sim3_tracker_test SOURCES sim3_tracker_test.cc se3_test_support.cc LIBS rsslam_tracking rsslam_sim)
rsslam_test(tracking_reference_test SOURCES tracking_reference_test.cc LIBS rsslam_tracking rsslam_sim)
rsslam_test(rs_se3_tracker_test SOURCES rs_se3_tracker_test.cc se3_test_support.cc LIBS rsslam_tracking rsslam_sim)
