rsslam_module(map SOURCES frame.cc compact_keyframe.cc
  PUBLIC_DEPS rsslam_camera rsslam_image rsslam_geometry)
rsslam_test(map_test SOURCES map_test.cc keyframe_rows_test.cc compact_keyframe_test.cc LIBS rsslam_map)
