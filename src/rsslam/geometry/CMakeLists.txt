rsslam_module(geometry PUBLIC_DEPS rsslam_util Eigen3::Eigen)
rsslam_test(geometry_test SOURCES geometry_test.cc LIBS rsslam_geometry)
