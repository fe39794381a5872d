rsslam_module(loop SOURCES constraints.cc
  PUBLIC_DEPS rsslam_tracking rsslam_optim rsslam_map rsslam_geometry rsslam_util)
rsslam_test(loop_test SOURCES constraints_test.cc LIBS rsslam_loop rsslam_sim)
