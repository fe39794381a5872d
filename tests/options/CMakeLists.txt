# The option table: one declaration per option, and what is made from it.
rsslam_test(option_table_test SOURCES option_table_test.cc LIBS rsslam_app LABELS unit)
rsslam_test(option_e2e_test SOURCES option_e2e_test.cc LIBS nlohmann_json::nlohmann_json LABELS e2e)
add_dependencies(option_e2e_test rsslam)
