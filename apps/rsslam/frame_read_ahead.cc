#include "frame_read_ahead.h"

#include <utility>

#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam::app {

FrameReadAhead::FrameReadAhead(Dataset* dataset, const InputOptions& input,
                               const Undistorter& undistorter, const std::atomic<bool>* stop)
    : dataset_(dataset),
      input_(input),
      undistorter_(undistorter),
      stop_(stop),
      queue_(static_cast<size_t>(input.read_ahead_frames)),
      thread_([this] { Loop(); }) {}

FrameReadAhead::~FrameReadAhead() {
  quit_.store(true);
  queue_.Close();  // a Push waiting for room returns at once
  if (thread_.joinable()) thread_.join();
}

void FrameReadAhead::Undistort(DatasetFrame* frame) const {
  if (undistorter_.is_identity()) return;
  ImageF out;
  undistorter_.Undistort(frame->image, &out);
  frame->image = std::move(out);
}

bool FrameReadAhead::Push(ReadItem item) { return !quit_.load() && queue_.Push(std::move(item)); }

void FrameReadAhead::Loop() {
  try {
    for (;;) {
      if (quit_.load() || (stop_ && stop_->load())) break;
      ReadItem item;
      try {
        Stopwatch watch;
        if (!dataset_->frames->Next(&item.frame)) break;
        decode_s_ += watch.ElapsedSeconds();
      } catch (const BadFrameError& e) {
        if (input_.on_bad_frame == BadFrame::kStop) {
          error_ = e.what();
          break;
        }
        item.readable = false;
        item.frame.index = e.index;
        item.frame.source_index = e.source_index;
        item.frame.t_s = e.t_s;
        item.reason = e.what();
      } catch (const InputError& e) {
        error_ = e.what();  // not a frame of its own (e.g. the video stream broke)
        break;
      }
      if (item.readable) {
        Stopwatch watch;
        Undistort(&item.frame);
        undistort_s_ += watch.ElapsedSeconds();
      }
      if (!Push(std::move(item))) break;
    }
  } catch (...) {
    failure_ = std::current_exception();
  }
  queue_.Close();  // end of stream: Next drains what is queued, then returns nullopt
}

std::optional<ReadItem> FrameReadAhead::Next() {
  Stopwatch watch;
  std::optional<ReadItem> item = queue_.Pop();
  wait_s_ += watch.ElapsedSeconds();
  if (item) return item;
  if (!joined_) {
    thread_.join();  // the fields it wrote are read after this
    joined_ = true;
  }
  if (failure_) std::rethrow_exception(failure_);
  return std::nullopt;
}

}  // namespace rsslam::app
