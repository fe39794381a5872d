# Planned experiments through GNU parallel and a one-node Slurm, against local stability runs.
rsslam_test(scaleout_e2e_test SOURCES scaleout_e2e_test.cc LIBS nlohmann_json::nlohmann_json
  LABELS e2e)
if(TARGET scaleout_e2e_test)
  add_dependencies(scaleout_e2e_test rsslam)
endif()
rsslam_test(run_results_test SOURCES run_results_test.cc LIBS rsslam_app LABELS unit)
