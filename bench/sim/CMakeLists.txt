add_executable(bench_sim bench_render.cc)
target_link_libraries(bench_sim PRIVATE rsslam_sim benchmark::benchmark)
