# The stability bookkeeping with scripted outcomes (fast), and `rsslam stability` end to end.
rsslam_test(stability_runner_test SOURCES stability_runner_test.cc LIBS rsslam_app LABELS unit)
rsslam_test(stability_cli_test SOURCES stability_cli_test.cc LIBS rsslam_io nlohmann_json::nlohmann_json
  LABELS e2e)
if(TARGET stability_cli_test)
  add_dependencies(stability_cli_test rsslam)
endif()
