// Reading a run's frames ahead of it: a thread of its own decodes and undistorts the dataset's
// images into a bounded queue, so that the tracking thread only tracks (decoding a PNG costs
// about as much as tracking the frame: docs/speed.md). The frames come out in the dataset's
// order with the unreadable ones among them (InputOptions::on_bad_frame), as reading them in the
// caller's thread would give them.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <thread>

#include "rsslam/camera/undistorter.h"
#include "rsslam/io/dataset.h"
#include "rsslam/util/bounded_queue.h"
#include "run_config.h"

namespace rsslam::app {

// One item of the stream: a frame (its image undistorted), or a frame that could not be read.
struct ReadItem {
  bool readable = true;
  DatasetFrame frame;  // readable: image undistorted; else index and t_s only
  std::string reason;  // unreadable: the reader's one-line error
};

class FrameReadAhead {
 public:
  // Starts reading `dataset`'s frames after those already taken from it. `stop` (may be null) is
  // polled between frames. Not owned; all must outlive this object.
  FrameReadAhead(Dataset* dataset, const InputOptions& input, const Undistorter& undistorter,
                 const std::atomic<bool>* stop);
  ~FrameReadAhead();  // stops the thread (items not taken are dropped)
  FrameReadAhead(const FrameReadAhead&) = delete;
  FrameReadAhead& operator=(const FrameReadAhead&) = delete;

  // The next item; nullopt at the end of the stream (the dataset's end, a stop, or an error that
  // ends reading: error()). Rethrows an unexpected exception of the reading thread.
  std::optional<ReadItem> Next();

  // Undistorts a frame read in the caller's thread the way the reading thread does.
  void Undistort(DatasetFrame* frame) const;

  // After Next() returned nullopt: the error that ended reading (empty at the dataset's end), and
  // the reading thread's time spent decoding and undistorting.
  const std::string& error() const { return error_; }
  double decode_s() const { return decode_s_; }
  double undistort_s() const { return undistort_s_; }
  // Time the caller waited in Next() for a frame not yet read.
  double wait_s() const { return wait_s_; }

 private:
  void Loop();
  bool Push(ReadItem item);  // false once the consumer is gone

  Dataset* dataset_;
  const InputOptions& input_;
  const Undistorter& undistorter_;
  const std::atomic<bool>* stop_;
  BoundedQueue<ReadItem> queue_;
  std::atomic<bool> quit_{false};
  // Written by the reading thread before it closes the queue; read after the stream ended.
  std::string error_;
  std::exception_ptr failure_;
  double decode_s_ = 0, undistort_s_ = 0;
  double wait_s_ = 0;
  bool joined_ = false;
  std::thread thread_;  // last: starts once the members above are made
};

}  // namespace rsslam::app
