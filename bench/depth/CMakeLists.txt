add_executable(bench_depth bench_depth.cc)
target_link_libraries(bench_depth PRIVATE rsslam_depth rsslam_testing benchmark::benchmark)
