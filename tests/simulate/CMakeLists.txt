# rsslam simulate through the CLI: option errors (fast) and one small complete sequence.
rsslam_test(simulate_cli_test SOURCES simulate_cli_test.cc LIBS rsslam_sim rsslam_image rsslam_util)
rsslam_test(simulate_output_test SOURCES simulate_output_test.cc
  LIBS rsslam_sim rsslam_image rsslam_util LABELS e2e)
if(TARGET simulate_cli_test)
  add_dependencies(simulate_cli_test rsslam)  # runs the CLI
endif()
