# End-to-end: loop closure on the simulator's loop preset, through the CLI.
rsslam_test(loop_closure_e2e_test SOURCES loop_closure_e2e_test.cc
  LIBS rsslam_io rsslam_eval nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(loop_closure_e2e_test rsslam)
rsslam_test(compact_keyframes_e2e_test SOURCES compact_keyframes_e2e_test.cc
  LIBS rsslam_io rsslam_eval rsslam_image nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(compact_keyframes_e2e_test rsslam)
