rsslam_module(window
  SOURCES options.cc frame.cc projection.cc normal_equations.cc linearize.cc select.cc window.cc
          marginalize.cc raw_rows.cc depth_correction.cc
  PUBLIC_DEPS rsslam_tracking rsslam_map rsslam_image rsslam_camera rsslam_geometry rsslam_util)
rsslam_test(window_test SOURCES projection_test.cc window_test.cc raw_rows_test.cc
            depth_correction_test.cc LIBS rsslam_window rsslam_testing)
