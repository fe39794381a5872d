# `rsslam demo` end to end on a short simulated sequence.
rsslam_test(demo_e2e_test SOURCES demo_e2e_test.cc LIBS nlohmann_json::nlohmann_json LABELS e2e)
if(TARGET demo_e2e_test)
  add_dependencies(demo_e2e_test rsslam)
endif()
