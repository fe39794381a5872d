// Ctrl-C for the long-running subcommands: the one process-wide flag, because a signal handler
// can reach nothing else. Run loops poll it between frames, finish the frame, write their outputs.
// SIGTERM (a batch system's cancel or pre-emption, `timeout`) is treated the same.
#pragma once

#include <atomic>

namespace rsslam::app {

// Installs the SIGINT and SIGTERM handler and returns the flag it sets.
std::atomic<bool>* InterruptFlag();

}  // namespace rsslam::app
