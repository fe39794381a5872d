# The default runs' trajectories, bit for bit, against hashes recorded before a refactor.
rsslam_test(golden_trajectory_test SOURCES golden_trajectory_test.cc LIBS nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(golden_trajectory_test rsslam)
