#include "rsslam/util/spill_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>
#include <stdexcept>

namespace rsslam {
namespace {

namespace fs = std::filesystem;

fs::path EmptyDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("rsslam_spill_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<uint8_t> Bytes(size_t n, uint8_t first) {
  std::vector<uint8_t> v(n);
  std::iota(v.begin(), v.end(), first);
  return v;
}

TEST(SpillFile, BlocksReadBackAsWrittenInAnyOrderAndNoFileIsLeftInTheFolder) {
  const fs::path dir = EmptyDir("roundtrip");
  SpillFile file(dir.string());
  const std::vector<uint8_t> a = Bytes(100000, 3), b = Bytes(7, 200), c = Bytes(65537, 9);
  const std::optional<SpillFile::Block> ba = file.Append(a), bb = file.Append(b),
                                        bc = file.Append(c);
  ASSERT_TRUE(ba && bb && bc) << file.error();
  EXPECT_EQ(file.Read(*bc), c);
  EXPECT_EQ(file.Read(*ba), a);
  EXPECT_EQ(file.Read(*bb), b);
  EXPECT_EQ(file.live_bytes(), a.size() + b.size() + c.size());
  // Unlinked as soon as it was made.
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(SpillFile, AReleasedBlockLeavesTheOthersReadable) {
  SpillFile file(EmptyDir("release").string());
  const std::vector<uint8_t> a = Bytes(300000, 1), b = Bytes(5000, 2);
  const auto ba = file.Append(a), bb = file.Append(b);
  ASSERT_TRUE(ba && bb);
  file.Release(*ba);
  EXPECT_EQ(file.live_bytes(), b.size());
  EXPECT_EQ(file.Read(*bb), b);
  const auto bc = file.Append(a);  // appended after, not over the released block
  ASSERT_TRUE(bc);
  EXPECT_EQ(bc->offset, a.size() + b.size());
  EXPECT_EQ(file.Read(*bc), a);
}

TEST(SpillFile, AFolderThatCannotHoldItIsReportedNotThrown) {
  const fs::path missing = EmptyDir("missing") / "no" / "such" / "folder";
  SpillFile file(missing.string());
  EXPECT_FALSE(file.Append(Bytes(10, 0)).has_value());
  EXPECT_NE(file.error().find(missing.string()), std::string::npos) << file.error();
  EXPECT_EQ(file.live_bytes(), 0u);
}

TEST(SpillFile, ABlockBeyondTheFileIsAnError) {
  SpillFile file(EmptyDir("short").string());
  const auto b = file.Append(Bytes(10, 0));
  ASSERT_TRUE(b);
  EXPECT_THROW(file.Read({b->offset, b->bytes + 1}), std::runtime_error);
}

}  // namespace
}  // namespace rsslam
