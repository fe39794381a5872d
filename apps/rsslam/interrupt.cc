#include "interrupt.h"

#include <csignal>

namespace rsslam::app {
namespace {
std::atomic<bool> g_interrupt{false};
}  // namespace

extern "C" void RsslamOnSigint(int) { g_interrupt.store(true); }

std::atomic<bool>* InterruptFlag() {
  std::signal(SIGINT, RsslamOnSigint);
  std::signal(SIGTERM, RsslamOnSigint);
  return &g_interrupt;
}

}  // namespace rsslam::app
