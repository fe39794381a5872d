# camera/: camera models (pinhole, radial-tangential, FOV, equidistant) behind one interface,
# and the undistorter to a pinhole output camera (which needs image/ for ImageF).
rsslam_module(camera
  SOURCES camera_model.cc pinhole_model.cc radtan_model.cc fov_model.cc equidistant_model.cc
          undistorter.cc
  PUBLIC_DEPS rsslam_geometry rsslam_image rsslam_util)
# OpenCV's calib3d is used only by the tests, as the reference for the radtan and fisheye maths.
rsslam_test(camera_test SOURCES camera_model_test.cc undistorter_test.cc
  LIBS rsslam_camera opencv_core opencv_calib3d)
