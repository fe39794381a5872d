// Video files through OpenCV's videoio (the only place io/ touches cv::VideoCapture).
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "rsslam/io/dataset_lists.h"
#include "rsslam/io/frame_source.h"
#include "rsslam/util/error.h"

namespace rsslam {
namespace {

// The times of a --timestamps file, line i for frame i.
std::vector<double> ReadVideoTimestamps(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the timestamps file for reading");
  const std::vector<TimesTxtEntry> entries = ParseTimesTxt(in, path);
  if (entries.empty())
    throw InputError(path, 0, "expected one timestamp per video frame, found none");
  std::vector<double> times;
  for (const TimesTxtEntry& e : entries) {
    const std::string index = std::to_string(times.size());
    if (!e.id.empty() && e.id != index) {
      throw InputError(path, e.line,
                       "expected frame index " + index +
                           " (one line per video frame, in order), found '" + e.id + "'");
    }
    times.push_back(e.t_s);
  }
  return times;
}

class VideoFrameSource : public FrameSource {
 public:
  VideoFrameSource(const std::string& path, const FrameSelection& sel, const VideoTiming& timing)
      : path_(path), timestamps_path_(timing.timestamps_path), selection_(sel) {
    selection_.Check();
    if (timing.fps > 0 && !timing.timestamps_path.empty())
      throw InputError(path, 0, "give either a frame rate or a timestamps file, not both");
    if (!(timing.fps >= 0) || timing.fps > 10000)
      throw InputError(path, 0, "expected a video frame rate in (0, 10000] Hz");
    if (!timestamps_path_.empty()) timestamps_ = ReadVideoTimestamps(timestamps_path_);
    // FFmpeg reads every common container; OpenCV's own MJPEG reader is the fallback for builds
    // without it. GStreamer is not tried: its plugins vary between machines (so would decoding)
    // and they leak on every probe of a file they cannot play.
    bool opened = false;
    for (int api : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG}) {
      try {
        opened = capture_.open(path, api) && capture_.isOpened();
      } catch (const cv::Exception&) {
        opened = false;
      }
      if (opened) break;
    }
    if (!opened) {
      throw InputError(path, 0, "cannot open as a video (unknown container or codec)");
    }
    fps_ = timing.fps > 0 ? timing.fps : capture_.get(cv::CAP_PROP_FPS);
    if (timestamps_.empty() && (!std::isfinite(fps_) || fps_ <= 0 || fps_ > 10000)) {
      throw InputError(path, 0,
                       "the video has no frame rate: give one with --fps, or its frames' times "
                       "with --timestamps FILE");
    }
    median_interval_s_ = timestamps_.empty() ? 1.0 / fps_ : MedianInterval(timestamps_);
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    if (std::isfinite(n) && n > 0) {
      const int64_t total = static_cast<int64_t>(n);
      if (selection_.start_index >= total) {
        throw InputError(path, 0,
                         "the start index " + std::to_string(selection_.start_index) +
                             " selects no frame: the video has " + std::to_string(total) +
                             " frames");
      }
      int64_t count = (total - selection_.start_index + selection_.stride - 1) / selection_.stride;
      if (selection_.max_frames > 0 && selection_.max_frames < count) count = selection_.max_frames;
      count_ = count;
    }
  }

  bool Next(DatasetFrame* frame) override {
    if (selection_.max_frames > 0 && yielded_ >= selection_.max_frames) return false;
    const int64_t target = selection_.start_index + yielded_ * selection_.stride;
    // Frames are decoded in order; skipping by grab() avoids relying on seeking, which is
    // inexact for many codecs.
    while (position_ < target) {
      if (!capture_.grab()) return NoMoreFrames(target);
      ++position_;
    }
    cv::Mat m;
    if (!capture_.read(m) || m.empty()) return NoMoreFrames(target);
    ++position_;
    if (m.depth() != CV_8U) throw InputError(path_, 0, "expected 8-bit video frames");
    frame->channels = m.channels();
    if (m.channels() == 3) {
      cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    } else if (m.channels() == 4) {
      cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
    } else if (m.channels() != 1) {
      throw InputError(path_, 0, "expected grey or colour video frames");
    }
    if (width_ == 0) {
      width_ = m.cols;
      height_ = m.rows;
    } else if (m.cols != width_ || m.rows != height_) {
      throw InputError(path_, 0,
                       "expected frames of " + std::to_string(width_) + "x" +
                           std::to_string(height_) + ", frame " + std::to_string(target) + " is " +
                           std::to_string(m.cols) + "x" + std::to_string(m.rows));
    }
    frame->image.Reset(m.cols, m.rows);
    for (int y = 0; y < m.rows; ++y) {
      const uint8_t* src = m.ptr<uint8_t>(y);
      float* dst = frame->image.row(y);
      for (int x = 0; x < m.cols; ++x) dst[x] = src[x];
    }
    frame->index = yielded_;
    frame->source_index = target;
    if (!timestamps_.empty() && target >= static_cast<int64_t>(timestamps_.size())) {
      throw InputError(timestamps_path_, 0,
                       "lists " + std::to_string(timestamps_.size()) + " timestamps, but " + path_ +
                           " has more frames (frame " + std::to_string(target) + ")");
    }
    frame->t_s = timestamps_.empty() ? static_cast<double>(target) / fps_ : timestamps_[target];
    frame->path = path_;
    frame->exposure_ms = -1;
    frame->bit_depth = 8;
    ++yielded_;
    return true;
  }

  std::optional<int64_t> frame_count() const override { return count_; }
  double median_frame_interval_s() const override { return median_interval_s_; }

 private:
  // The end of the stream; before any frame was decoded it means there was nothing to read.
  bool NoMoreFrames(int64_t target) const {
    if (yielded_ == 0) {
      throw InputError(
          path_, 0, "no video frame could be decoded at or after index " + std::to_string(target));
    }
    return false;
  }

  std::string path_;
  std::string timestamps_path_;
  std::vector<double> timestamps_;  // empty: t_i = i / fps_
  FrameSelection selection_;
  cv::VideoCapture capture_;
  double fps_ = 0;
  double median_interval_s_ = 0;
  std::optional<int64_t> count_;
  int64_t position_ = 0;
  int64_t yielded_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> MakeVideoFrameSource(const std::string& path,
                                                  const FrameSelection& selection,
                                                  const VideoTiming& timing) {
  return std::make_unique<VideoFrameSource>(path, selection, timing);
}

}  // namespace rsslam
