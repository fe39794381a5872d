# rsslam simulate through the CLI: option errors (fast) and one small complete sequence.
rsslam_test(simulate_cli_test SOURCES simulate_cli_test.cc LIBS rsslam_sim rsslam_image rsslam_util)
rsslam_test(simulate_output_test SOURCES simulate_output_test.cc
  LIBS rsslam_sim rsslam_image rsslam_util LABELS e2e)
# Twins along recorded motion: ground truth vs the stated similarity, and on ../shared/data the
# smoothing of real recordings and every twin of scripts/real-motion-twins.sh in every mode.
rsslam_test(recorded_motion_test SOURCES recorded_motion_test.cc
  LIBS rsslam_sim rsslam_io rsslam_util nlohmann_json::nlohmann_json LABELS e2e)
if(TARGET recorded_motion_test)
  add_dependencies(recorded_motion_test rsslam)
endif()
if(TARGET simulate_cli_test)
  add_dependencies(simulate_cli_test rsslam)  # runs the CLI
endif()
