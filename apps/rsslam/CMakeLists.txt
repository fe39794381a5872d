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

# The report page of `rsslam view` (view/) and Debian's three.js (libjs-three) are built into the
# binary (view_assets.h), so rsslam finds them from any build tree, clone or install.
find_path(RSSLAM_THREE_JS_DIR three.min.js PATHS /usr/share/javascript/three
  DOC "Folder of three.min.js and examples/js/controls/OrbitControls.js (Debian: libjs-three)")
set(RSSLAM_VIEW_FILES ${CMAKE_CURRENT_SOURCE_DIR}/view/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/view/view.css ${CMAKE_CURRENT_SOURCE_DIR}/view/scene.js
  ${CMAKE_CURRENT_SOURCE_DIR}/view/plots.js ${CMAKE_CURRENT_SOURCE_DIR}/view/view.js)
set(RSSLAM_ORBIT_JS ${RSSLAM_THREE_JS_DIR}/examples/js/controls/OrbitControls.js)
if(RSSLAM_THREE_JS_DIR AND EXISTS ${RSSLAM_ORBIT_JS})
  list(APPEND RSSLAM_VIEW_FILES ${RSSLAM_THREE_JS_DIR}/three.min.js ${RSSLAM_ORBIT_JS})
else()
  message(WARNING "three.js not found (install libjs-three or set RSSLAM_THREE_JS_DIR): "
                  "rsslam view will refuse to write reports")
endif()
string(REPLACE ";" "|" RSSLAM_VIEW_FILES_ARG "${RSSLAM_VIEW_FILES}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cc
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/view_assets.cc
          "-DFILES=${RSSLAM_VIEW_FILES_ARG}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${RSSLAM_VIEW_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the report page and three.js" VERBATIM)
target_sources(rsslam_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cc)

add_executable(rsslam ${RSSLAM_CMD_SOURCES})
target_link_libraries(rsslam PRIVATE rsslam_app)
install(TARGETS rsslam RUNTIME DESTINATION bin)
