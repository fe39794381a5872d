// Everything a run is made with, in one tree declared once (util/option_spec.h): the input (which
// dataset, calibration, frames, readout) and the system's options. Flags, --config files,
// summary.json's "options" block and the stability experiment's setup all come from it
// (option_table.h); summary.json's block is itself a config that repeats the run.
#pragma once

#include <cstdint>
#include <string>

#include "rsslam/system/options.h"
#include "rsslam/util/option_spec.h"

namespace rsslam::app {

// What a frame that cannot be read (truncated, empty, of another size) does to a run.
enum class BadFrame {
  kSkip,  // dropped with a warning, marked in frames.csv; the run tracks across the gap
  kStop,  // the run ends there (the frames before are kept and written)
};
EnumNames<BadFrame> BadFrameNames();

// Which of the map's points pointcloud.ply gets (docs/speed.md: their sizes).
enum class CloudMode {
  kSparse,     // merged over the keyframes: one point per voxel of about two pixels' footprint
  kKeyframes,  // every keyframe's estimates on every second pixel row and column
  kFull,       // every keyframe's every estimate (surfaces seen by many keyframes repeat)
};
EnumNames<CloudMode> CloudModeNames();

struct InputOptions {
  std::string dataset;      // any layout OpenDataset knows
  std::string calibration;  // empty: the dataset's own
  double readout_s = -1;    // whole-frame readout time; −1: the calibration's
  int64_t start = 0;        // first frame (listing position)
  int64_t max_frames = -1;  // −1: all
  bool allow_missing_tail = false;
  BadFrame on_bad_frame = BadFrame::kSkip;
  double fps = 0;             // video: instead of the container's rate; image folder: t_i = i / fps
  std::string timestamps;     // video: one timestamp per frame (io/frame_source.h VideoTiming)
  int read_ahead_frames = 4;  // decoded ahead of the run by the reading thread
  template <class V>
  void Visit(V& v) {
    v(dataset, Opt("dataset",
                   "Dataset folder or video (image folder + times.txt, TUM monoVO, TUM RGB-D, "
                   "EuRoC/ASL, simulator output)")
                   .Flag("--dataset"));
    v(calibration, Opt("calibration",
                       "Calibration file (camera.txt, Kalibr, OpenCV, EuRoC sensor.yaml or rsslam "
                       "YAML); default: the dataset's own")
                       .Flag("--calib"));
    v(readout_s, Opt("readout_s",
                     "Rolling-shutter readout time of the whole frame, overriding "
                     "the calibration's (-1: the calibration's)")
                     .Unit("s")
                     .Range(-1, 1)
                     .Flag("--readout"));
    v(start, Opt("start", "First frame (listing position)").Min(0).Flag("--start"));
    v(max_frames,
      Opt("max_frames", "At most this many frames (-1: all)").Min(-1).Flag("--max-frames"));
    v(allow_missing_tail, Opt("allow_missing_tail",
                              "End at the first missing listed image when all later ones are "
                              "missing too (a cut-down copy of a longer sequence)")
                              .Flag("--allow-missing-tail"));
    v(fps, Opt("fps",
               "Frame rate of a video (instead of its container's) or of an image folder "
               "without times.txt (0: none)")
               .Unit("Hz")
               .Range(0, 10000)
               .Flag("--fps"));
    v(timestamps, Opt("timestamps",
                      "Video: a file of one timestamp per frame in seconds "
                      "('t' or 'index t' per line, as times.txt)")
                      .Flag("--timestamps"));
    v.Enum(
        on_bad_frame,
        Opt("on_bad_frame", "An unreadable or wrong-sized frame: skip (warn, mark it lost) | stop")
            .Flag("--on-bad-frame"),
        BadFrameNames());
    v(read_ahead_frames, Opt("read_ahead_frames", "Frames decoded ahead of the run").Range(1, 64));
  }
};

// What the run writes besides its trajectories.
struct OutputOptions {
  CloudMode cloud = CloudMode::kSparse;
  template <class V>
  void Visit(V& v) {
    v.Enum(cloud,
           Opt("cloud",
               "pointcloud.ply: sparse (one point per voxel over all keyframes) | "
               "keyframes (each keyframe's points, every 2nd row and column) | full")
               .Flag("--cloud"),
           CloudModeNames());
  }
};

struct RunConfig {
  InputOptions input;
  OutputOptions output;
  system::SystemOptions system;
  template <class V>
  void Visit(V& v) {
    v.Group(input, "input");
    v.Group(output, "output");
    system.Visit(v);  // the system's options at the top level
  }
};

}  // namespace rsslam::app
