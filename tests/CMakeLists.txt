# End-to-end tests (through the CLI and across modules). Each file adds its own targets.
file(GLOB RSSLAM_E2E_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(list ${RSSLAM_E2E_LISTS})
  get_filename_component(dir ${list} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
