add_executable(bench_rectify bench_rectify.cc)
target_link_libraries(bench_rectify PRIVATE rsslam_rs benchmark::benchmark)
