#include "rsslam/util/progress.h"

#include <unistd.h>

#include <algorithm>

namespace rsslam {

Progress::Progress(std::string label, long total, Mode mode, std::FILE* stream)
    : label_(std::move(label)), total_(total), mode_(mode), stream_(stream) {
  if (mode_ == Mode::kAuto) mode_ = isatty(fileno(stream_)) ? Mode::kBar : Mode::kLines;
}

Progress::~Progress() {
  if (!finished_) Finish();
}

double Progress::Rate(long done) const {
  const double s = clock_.ElapsedSeconds();
  return s > 0 ? done / s : 0.0;
}

void Progress::Update(long done, const std::string& state) {
  last_done_ = done;
  if (mode_ == Mode::kQuiet) return;
  const double now = clock_.ElapsedSeconds();
  // Redraw a bar at ≤ 10 Hz; print a plain line at most every 5 s.
  const double min_interval = mode_ == Mode::kBar ? 0.1 : 5.0;
  if (now - last_draw_s_ < min_interval) return;
  last_draw_s_ = now;
  Draw(done, state, false);
}

void Progress::Finish(const std::string& state) {
  if (finished_) return;
  finished_ = true;
  if (mode_ == Mode::kQuiet) return;
  Draw(last_done_, state, true);
}

void Progress::Draw(long done, const std::string& state, bool final_line) {
  const double rate = Rate(done);
  if (mode_ == Mode::kBar) {
    const int width = 30;
    std::string bar;
    if (total_ > 0) {
      const int filled = static_cast<int>(width * std::min(1.0, double(done) / total_));
      bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
    }
    std::fprintf(stream_, "\r%s %s%ld", label_.c_str(), bar.c_str(), done);
    if (total_ > 0) std::fprintf(stream_, "/%ld", total_);
    std::fprintf(stream_, "  %.1f/s  %s\033[K", rate, state.c_str());
    if (final_line) std::fputc('\n', stream_);
  } else {
    std::fprintf(stream_, "%s: %ld", label_.c_str(), done);
    if (total_ > 0) std::fprintf(stream_, "/%ld", total_);
    std::fprintf(stream_, " (%.1f/s)%s%s\n", rate, state.empty() ? "" : " ", state.c_str());
  }
  std::fflush(stream_);
}

}  // namespace rsslam
