# Trajectory evaluation against numbers computed by other tools (evo, the TUM benchmark scripts,
# kitti-odom-eval) on real data, and the `rsslam eval` command line.
rsslam_test(eval_real_data_test SOURCES eval_real_data_test.cc LIBS rsslam_eval rsslam_io
  LABELS e2e)
rsslam_test(eval_cli_test SOURCES eval_cli_test.cc LIBS rsslam_io nlohmann_json::nlohmann_json
  LABELS e2e)
if(TARGET eval_cli_test)
  add_dependencies(eval_cli_test rsslam)
endif()
