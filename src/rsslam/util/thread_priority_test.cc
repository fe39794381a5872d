#include "rsslam/util/thread_priority.h"

#include <gtest/gtest.h>

#include <thread>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace rsslam {
namespace {

#if defined(__linux__)
int ThisThreadNice() { return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); }

TEST(ThreadPriority, RaisesTheNiceValueOfTheCallingThreadOnly) {
  const int before = ThisThreadNice();
  int inside_before = 0, inside_after = 0;
  bool ok = false;
  std::thread worker([&] {
    inside_before = ThisThreadNice();
    ok = LowerThisThreadPriority(3);
    inside_after = ThisThreadNice();
  });
  worker.join();
  EXPECT_EQ(inside_before, before);
  if (before <= 16) {
    EXPECT_TRUE(ok);
    EXPECT_EQ(inside_after, inside_before + 3);
  } else {
    EXPECT_EQ(inside_after, 19);  // clamped
  }
  EXPECT_EQ(ThisThreadNice(), before);  // the caller's thread is untouched
}
#endif

TEST(ThreadPriority, ZeroChangesNothing) { EXPECT_FALSE(LowerThisThreadPriority(0)); }

}  // namespace
}  // namespace rsslam
