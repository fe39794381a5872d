# End-to-end: rolling-shutter rectification in the running system and `rsslam rectify`, on
# simulated sequences (and TUM fr3_teddy when the shared data is present).
rsslam_test(rectify_e2e_test SOURCES rectify_e2e_test.cc
  LIBS rsslam_io rsslam_eval rsslam_image nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(rectify_e2e_test rsslam)
rsslam_test(system_rectify_test SOURCES system_rectify_test.cc LIBS rsslam_experiments rsslam_sim
  LABELS e2e)
rsslam_test(aware_e2e_test SOURCES aware_e2e_test.cc
  LIBS rsslam_io rsslam_eval nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(aware_e2e_test rsslam)
