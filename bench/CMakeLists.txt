# Benchmarks: one executable per bench_*.cc, linked against every module it names.
# Speed targets are checked here, never by timed tests.
file(GLOB RSSLAM_BENCH_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(list ${RSSLAM_BENCH_LISTS})
  get_filename_component(dir ${list} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
