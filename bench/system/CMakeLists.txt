add_executable(bench_system bench_system.cc)
target_link_libraries(bench_system PRIVATE rsslam_system rsslam_sim rsslam_eval benchmark::benchmark)
