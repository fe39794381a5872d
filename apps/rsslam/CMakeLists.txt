# The subcommands (main.cc, cmd_*.cc) make the executable; the pieces they share (running a
# dataset, flags → Options, the stability runner, the demo report) are a library so the tests
# can step them without going through the CLI.
file(GLOB RSSLAM_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/main.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
file(GLOB RSSLAM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM RSSLAM_APP_SOURCES ${RSSLAM_CMD_SOURCES})
add_library(rsslam_app STATIC ${RSSLAM_APP_SOURCES})
target_include_directories(rsslam_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Every module the subcommands use; a module that is not there yet is simply not linked.
set(RSSLAM_APP_MODULES util geometry camera image map io eval sim tracking depth rs optim loop system
    experiments)
foreach(m ${RSSLAM_APP_MODULES})
  if(TARGET rsslam_${m})
    target_link_libraries(rsslam_app PUBLIC rsslam_${m})
  endif()
endforeach()
target_link_libraries(rsslam_app PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp
                      Threads::Threads)

add_executable(rsslam ${RSSLAM_CMD_SOURCES})
target_link_libraries(rsslam PRIVATE rsslam_app)
install(TARGETS rsslam RUNTIME DESTINATION bin)
