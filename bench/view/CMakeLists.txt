# The report page's cost with a large map: a synthetic run of N points through `rsslam view`'s
# writer, opened in headless Chromium (needs Debian's chromium).
add_executable(bench_view_page bench_view_page.cc ${PROJECT_SOURCE_DIR}/tests/view/headless_chromium.cc)
target_include_directories(bench_view_page PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_view_page PRIVATE rsslam_app)
