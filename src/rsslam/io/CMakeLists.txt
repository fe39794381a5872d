# io/: dataset readers, calibration parsers, trajectory / PLY / JSON writers. Every .cc here is
# part of the library except *_test.cc, which form the io unit tests.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(REMOVE_ITEM IO_SOURCES ${IO_TESTS})
rsslam_module(io SOURCES ${IO_SOURCES}
  PUBLIC_DEPS rsslam_util rsslam_camera rsslam_geometry rsslam_image
  PRIVATE_DEPS yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
if(IO_TESTS)
  rsslam_test(io_test SOURCES ${IO_TESTS} LIBS rsslam_io yaml-cpp opencv_core opencv_imgcodecs
    opencv_videoio)
endif()
