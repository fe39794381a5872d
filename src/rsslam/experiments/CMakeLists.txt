# Experiments: the oracle hooks and the simulator's truth (never linked into the default path).
rsslam_module(experiments SOURCES truth.cc sim_truth.cc oracle_hooks.cc
  PUBLIC_DEPS rsslam_system rsslam_window rsslam_io rsslam_rs)
rsslam_test(experiments_test SOURCES truth_test.cc LIBS rsslam_experiments)
