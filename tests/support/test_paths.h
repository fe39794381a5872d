// Paths for tests: the source tree, a scratch folder, the CLI binary and the shared real-data
// folder. Real data lives beside the checkout (../shared/data); RSSLAM_DATA_DIR overrides it.
// Tests that need real data call RSSLAM_REQUIRE_DATA(sub) and are skipped with the reason
// printed where it is absent (a user's fresh clone does not have it).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace rsslam::testing {

inline std::filesystem::path SourceDir() { return RSSLAM_SOURCE_DIR; }
inline std::filesystem::path CliPath() { return RSSLAM_CLI; }

// A fresh, empty scratch folder per name, under the build tree.
inline std::filesystem::path ScratchDir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(RSSLAM_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("RSSLAM_DATA_DIR")) return env;
  return SourceDir().parent_path() / "shared" / "data";
}

}  // namespace rsslam::testing

#define RSSLAM_REQUIRE_DATA(sub)                                                          \
  do {                                                                                    \
    const auto rsslam_data_path_ = ::rsslam::testing::SharedDataDir() / (sub);            \
    if (!std::filesystem::exists(rsslam_data_path_)) {                                    \
      GTEST_SKIP() << "real data not present at " << rsslam_data_path_.string()           \
                   << " (set RSSLAM_DATA_DIR to the shared data folder to run this test)"; \
    }                                                                                     \
  } while (0)
