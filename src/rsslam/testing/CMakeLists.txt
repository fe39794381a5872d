# Test-only: shared test scenes and helpers of the unit tests and benchmarks (simulated scenes,
# keyframes with exact depth, tracking frames, test sequences). Never linked into the product.
rsslam_module(testing SOURCES se3_support.cc
  PUBLIC_DEPS rsslam_system rsslam_tracking rsslam_depth rsslam_sim)
