add_executable(bench_camera bench_camera.cc)
target_link_libraries(bench_camera PRIVATE rsslam_camera benchmark::benchmark)
