add_executable(bench_tracking bench_tracking.cc)
target_link_libraries(bench_tracking PRIVATE rsslam_tracking rsslam_sim benchmark::benchmark)
target_include_directories(bench_tracking PRIVATE ${PROJECT_SOURCE_DIR}/src)
