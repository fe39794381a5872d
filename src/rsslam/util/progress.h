// Progress reporting for long commands (simulate, run, stability): a one-line bar redrawn in
// place on a terminal, plain lines at a bounded rate otherwise (logs, CI), nothing when quiet.
#pragma once

#include <cstdio>
#include <string>

#include "rsslam/util/timer.h"

namespace rsslam {

class Progress {
 public:
  enum class Mode { kAuto, kBar, kLines, kQuiet };
  // `total` may be 0 when unknown. Output goes to `stream` (stderr by default).
  Progress(std::string label, long total, Mode mode = Mode::kAuto, std::FILE* stream = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Reports `done` items finished, with an optional short state text ("tracking", "LOST").
  void Update(long done, const std::string& state = "");
  // Final line (called by the destructor if not called before).
  void Finish(const std::string& state = "");

  // Items per second since construction.
  double Rate(long done) const;

 private:
  void Draw(long done, const std::string& state, bool final_line);
  std::string label_;
  long total_;
  Mode mode_;
  std::FILE* stream_;
  Stopwatch clock_;
  double last_draw_s_ = -1e9;
  long last_done_ = 0;
  bool finished_ = false;
};

}  // namespace rsslam
