#include "rsslam/util/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace rsslam {
namespace {

std::string Drain(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[256];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(Progress, PlainLinesModeWritesNoEscapeCodesAndAFinalCount) {
  std::FILE* f = std::tmpfile();
  {
    Progress p("frames", 10, Progress::Mode::kLines, f);
    p.Update(3);
    p.Finish("done");
  }
  const std::string out = Drain(f);
  std::fclose(f);
  EXPECT_EQ(out.find('\033'), std::string::npos);
  EXPECT_NE(out.find("frames: 3/10"), std::string::npos) << out;
  EXPECT_NE(out.find("done"), std::string::npos);
}

TEST(Progress, QuietModeWritesNothing) {
  std::FILE* f = std::tmpfile();
  {
    Progress p("frames", 10, Progress::Mode::kQuiet, f);
    p.Update(5);
  }
  EXPECT_TRUE(Drain(f).empty());
  std::fclose(f);
}

}  // namespace
}  // namespace rsslam
