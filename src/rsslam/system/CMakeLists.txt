file(GLOB SYSTEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
file(GLOB SYSTEM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(REMOVE_ITEM SYSTEM_SOURCES ${SYSTEM_TESTS})
rsslam_module(system SOURCES ${SYSTEM_SOURCES}
  PUBLIC_DEPS rsslam_tracking rsslam_depth rsslam_rs rsslam_optim rsslam_loop rsslam_map
              rsslam_window)
if(SYSTEM_TESTS)
  rsslam_test(system_test SOURCES ${SYSTEM_TESTS} LIBS rsslam_system rsslam_testing rsslam_eval LABELS e2e)
endif()
