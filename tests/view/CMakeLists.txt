# `rsslam view`: the report's data (unit) and the page in a real headless Chromium (e2e; skipped
# with the reason printed where no Chromium is installed).
rsslam_test(view_report_test SOURCES view_report_test.cc LIBS rsslam_app LABELS unit)
rsslam_test(view_browser_test SOURCES view_browser_test.cc headless_chromium.cc
  LIBS rsslam_io rsslam_eval nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
  LABELS e2e)
if(TARGET view_browser_test)
  add_dependencies(view_browser_test rsslam)
endif()
