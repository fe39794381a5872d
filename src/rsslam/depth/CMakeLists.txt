rsslam_module(depth
  SOURCES options.cc stereo.cc row_stereo.cc depth_update.cc regularize.cc propagate.cc init.cc
          keyframe_selection.cc
  PUBLIC_DEPS rsslam_map rsslam_image rsslam_camera rsslam_geometry rsslam_util
  PRIVATE_DEPS Threads::Threads)

rsslam_test(depth_test SOURCES depth_test.cc
  LIBS rsslam_depth rsslam_testing)
rsslam_test(regularize_test SOURCES regularize_test.cc LIBS rsslam_depth)
rsslam_test(depth_e2e_test SOURCES depth_e2e_test.cc
  LIBS rsslam_depth rsslam_testing LABELS e2e)
rsslam_test(row_stereo_test SOURCES row_stereo_test.cc
  LIBS rsslam_depth rsslam_testing)
