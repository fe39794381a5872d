rsslam_module(optim SOURCES pose_graph.cc PUBLIC_DEPS rsslam_geometry PRIVATE_DEPS Ceres::ceres)
rsslam_test(optim_test SOURCES pose_graph_test.cc LIBS rsslam_optim Ceres::ceres)
