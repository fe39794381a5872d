rsslam_module(image SOURCES image.cc image_io.cc sample.cc
  PUBLIC_DEPS rsslam_util Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs)
rsslam_test(image_test SOURCES image_test.cc LIBS rsslam_image)
