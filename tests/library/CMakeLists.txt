# The README's library example, built as users would build it (against the modules' targets)
# and run on a simulated sequence.
add_executable(library_example ${PROJECT_SOURCE_DIR}/examples/library_example.cc)
target_link_libraries(library_example PRIVATE rsslam_system rsslam_io)
rsslam_test(library_example_test SOURCES library_example_test.cc LIBS rsslam_io rsslam_eval LABELS e2e)
add_dependencies(library_example_test rsslam library_example)
target_compile_definitions(library_example_test PRIVATE
  RSSLAM_LIBRARY_EXAMPLE="$<TARGET_FILE:library_example>")
