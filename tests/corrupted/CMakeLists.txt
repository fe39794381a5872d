# Corrupted and odd inputs end to end through the CLI: each case has a defined outcome (a one-line
# error naming the file and line, or a recovery counted in summary.json) and leaves the outputs of
# the frames already processed intact.
rsslam_test(corrupted_input_test SOURCES corrupted_input_test.cc
  LIBS rsslam_io rsslam_image opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(corrupted_input_test rsslam)
