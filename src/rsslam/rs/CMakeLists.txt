rsslam_module(rs SOURCES depth_grid.cc motion.cc readout_search.cc rectifier.cc trajectory_motion.cc PUBLIC_DEPS rsslam_camera rsslam_image rsslam_geometry rsslam_map)
rsslam_test(rs_test SOURCES depth_grid_test.cc readout_search_test.cc rectifier_test.cc rectifier_sim_test.cc trajectory_motion_test.cc LIBS rsslam_rs rsslam_sim)
