#include "rsslam/util/thread_priority.h"

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#endif

namespace rsslam {

bool LowerThisThreadPriority(int increment) {
  if (increment <= 0) return false;
#if defined(__linux__)
  // On Linux, PRIO_PROCESS with a thread id addresses that thread alone (setpriority(2), NOTES).
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return false;
  return setpriority(PRIO_PROCESS, tid, std::min(19, current + increment)) == 0;
#else
  return false;
#endif
}

}  // namespace rsslam
