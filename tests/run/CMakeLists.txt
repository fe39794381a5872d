# End-to-end: rsslam simulate → rsslam run → rsslam eval, through the CLI.
rsslam_test(run_e2e_test SOURCES run_e2e_test.cc LIBS rsslam_io rsslam_eval nlohmann_json::nlohmann_json
  opencv_core opencv_imgcodecs opencv_videoio LABELS e2e)
add_dependencies(run_e2e_test rsslam)
rsslam_test(cloud_modes_test SOURCES cloud_modes_test.cc LIBS rsslam_io nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(cloud_modes_test rsslam)
