#include "run_pipeline.h"

#include <cstdint>
#include <cstdio>
#include <deque>
#include <optional>
#include <utility>

#include "frame_read_ahead.h"
#include "option_table.h"
#include "rs_frame_keeper.h"
#include "rsslam/io/dataset_calibration.h"
#include "rsslam/system/bootstrap_replay.h"
#include "rsslam/util/error.h"
#include "rsslam/util/progress.h"
#include "rsslam/util/timer.h"
#include "run_camera.h"
#include "run_outputs.h"

namespace rsslam::app {

DatasetOptions ToDatasetOptions(const InputOptions& input) {
  DatasetOptions o;
  o.selection.start_index = input.start;
  o.selection.max_frames = input.max_frames;
  o.allow_missing_tail = input.allow_missing_tail;
  o.frame_rate_hz = input.fps;
  o.video_timestamps_path = input.timestamps;
  return o;
}

Calibration LoadRunCalibration(const InputOptions& input, const Dataset& dataset) {
  const DatasetCalibration c = ResolveDatasetCalibration(dataset, input.calibration);
  if (!c.note.empty()) std::fprintf(stderr, "%s\n", c.note.c_str());
  return c.calibration;
}

namespace {

// The frames that could not be read (InputOptions::on_bad_frame skip): each is warned about
// when it comes out of the reader, and its frames.csv row is written in index order
// (FlushBefore).
class SkippedFrames {
 public:
  void Add(const ReadItem& item) {
    std::fprintf(stderr, "rsslam: warning: %s (frame %lld skipped)\n", item.reason.c_str(),
                 static_cast<long long>(item.frame.source_index));
    skipped_.push_back({item.frame.source_index, item.frame.t_s, item.reason});
    if (first_error_.empty()) first_error_ = item.reason;
    ++count_;
  }
  // The rows of the skipped frames before `index` (all: the end).
  void FlushBefore(int64_t index, RunOutputWriter* writer) {
    while (!skipped_.empty() && skipped_.front().index < index) {
      writer->OnBadFrame(skipped_.front().index, skipped_.front().t_s, skipped_.front().reason);
      skipped_.pop_front();
    }
  }
  int64_t count() const { return count_; }
  const std::string& first_error() const { return first_error_; }

 private:
  struct Skipped {
    int64_t index;
    double t_s;
    std::string reason;
  };
  std::deque<Skipped> skipped_;
  std::string first_error_;
  int64_t count_ = 0;
};

// Frames read and not yet given to the run, in order.
class PendingFrames {
 public:
  PendingFrames(FrameReadAhead* reader, SkippedFrames* skipped)
      : reader_(reader), skipped_(skipped) {}
  // Reads the next readable frame into the back; false at the end of the stream.
  bool ReadNext() {
    while (std::optional<ReadItem> item = reader_->Next()) {
      if (item->readable) {
        frames_.push_back(std::move(item->frame));
        return true;
      }
      skipped_->Add(*item);
    }
    return false;
  }
  std::deque<DatasetFrame>& frames() { return frames_; }

 private:
  FrameReadAhead* reader_;
  SkippedFrames* skipped_;
  std::deque<DatasetFrame> frames_;
};

// Where the run's wall time went outside the system's own stage timers (summary.json's
// "pipeline_s"; the reading thread's figures are its own time, overlapping the run).
struct PipelineTimes {
  double probe_s = 0, feed_s = 0, finish_s = 0;
};

nlohmann::json SummaryExtra(const RunRequest& request, const Dataset& dataset,
                            const RunCamera& camera, const RunOutcome& outcome, size_t probe_frames,
                            const std::optional<system::System::CarriedDepth>& carried) {
  nlohmann::json extra;
  extra["dataset"] = request.config.input.dataset;
  extra["dataset_layout"] = DatasetLayoutName(dataset.layout);
  extra["calibration"] = camera.calibration_source;
  extra["camera"] = ToJson(camera);
  extra["interrupted"] = outcome.interrupted;
  extra["read_error"] = outcome.error;
  extra["wall_s"] = outcome.wall_s;
  extra["frames_per_s"] = outcome.frames_per_s;
  extra["bootstrap_replay"] = {{"probe_frames", probe_frames},
                               {"seeded", carried.has_value()},
                               {"from_keyframe", carried ? carried->from_keyframe : -1},
                               {"coverage", carried ? carried->coverage : 0.0}};
  return extra;
}

// Two-pass bootstrap (system/bootstrap_replay.h): the first frames go to a probe and are kept in
// `pending`; the run starts from the probe's depth and takes them again before reading on.
std::optional<system::System::CarriedDepth> RunProbe(const system::SystemOptions& options,
                                                     const std::atomic<bool>* stop,
                                                     PendingFrames* pending, size_t* probe_frames,
                                                     PipelineTimes* times) {
  if (options.bootstrap.replay_frames <= 0 || pending->frames().empty()) return std::nullopt;
  Stopwatch watch;
  system::BootstrapProbe probe(options);
  while (!(stop && stop->load())) {
    const DatasetFrame& f = pending->frames().back();
    if (!probe.Feed(f.source_index, f.t_s, f.image) || !pending->ReadNext()) break;
  }
  *probe_frames = static_cast<size_t>(probe.frames());
  std::optional<system::System::CarriedDepth> carried = probe.Result();
  times->probe_s = watch.ElapsedSeconds();
  return carried;
}

// The frames fed to the run.
struct FeedCounts {
  int64_t done = 0;
  int64_t colour_frames = 0, wide_frames = 0;  // converted to 8-bit grey on reading
};

// Feeds every frame to `slam`, the probe's first, until the end of the stream or a stop (polled
// between frames once the probe's frames are fed again).
FeedCounts FeedAll(const RunRequest& request, size_t probe_frames, const std::atomic<bool>* stop,
                   PendingFrames* pending, SkippedFrames* skipped, system::System* slam,
                   RunOutputWriter* writer, RsFrameKeeper* rs_frame, RunOutcome* outcome,
                   std::optional<int64_t> total, PipelineTimes* times) {
  Progress progress("frames", total ? static_cast<long>(*total) : 0,
                    request.quiet ? Progress::Mode::kQuiet : Progress::Mode::kAuto);
  FeedCounts n;
  std::deque<DatasetFrame>& frames = pending->frames();
  while (!frames.empty()) {
    const bool probed = static_cast<size_t>(n.done) < probe_frames;
    if (!probed && stop && stop->load()) {
      outcome->interrupted = true;
      break;
    }
    const DatasetFrame f = std::move(frames.front());
    frames.pop_front();
    n.colour_frames += f.channels > 1;
    n.wide_frames += f.bit_depth > 8;
    // The dataset's own frame index (its listing position), so that --start N numbers the
    // frames as the dataset does.
    skipped->FlushBefore(f.source_index, writer);
    Stopwatch watch;
    const system::FrameResult r = slam->Feed(f.source_index, f.t_s, f.image);
    times->feed_s += watch.ElapsedSeconds();
    rs_frame->Offer(r, f.image);
    ++n.done;
    progress.Update(n.done, r.tracked() ? std::string("kf ") + std::to_string(r.keyframe_id)
                                        : std::string("LOST ") + r.loss_reason);
    if (frames.empty()) pending->ReadNext();
  }
  if (stop && stop->load()) outcome->interrupted = true;
  progress.Finish(outcome->interrupted ? "interrupted" : "done");
  return n;
}

}  // namespace

RunOutcome RunOnDataset(const RunRequest& request, const std::atomic<bool>* stop) {
  const InputOptions& input = request.config.input;
  Dataset dataset = OpenDataset(input.dataset, ToDatasetOptions(input));
  const RunCamera camera = ResolveRunCamera(request.config, dataset);
  for (const std::string& line : camera.notes) std::fprintf(stderr, "%s\n", line.c_str());
  for (const std::string& line : camera.warnings) std::fprintf(stderr, "%s\n", line.c_str());
  if (!request.quiet) std::printf("%s", Describe(camera).c_str());
  std::fflush(stdout);
  const Calibration& calib = camera.calibration;
  system::SystemOptions options = camera.options;
  options.keyframe_cache_dir = request.out_dir;  // old keyframes wait beside the outputs
  const Undistorter undistorter = calib.MakeUndistorter();
  std::unique_ptr<system::ExperimentHooks> hooks;
  if (request.make_hooks) hooks = request.make_hooks(options);

  RunOutcome outcome;
  // The first frame is read before any output is written: an unreadable first image, or one of
  // another size than the calibration's, fails like a bad calibration, with no output folder.
  DatasetFrame frame;
  const bool have_frame = dataset.frames->Next(&frame);
  if (have_frame && (frame.image.width() != calib.input->width() ||
                     frame.image.height() != calib.input->height())) {
    throw InputError(frame.path, 0,
                     "expected an image of " + std::to_string(calib.input->width()) + "x" +
                         std::to_string(calib.input->height()) + " as calibrated in " + calib.path +
                         ", found " + std::to_string(frame.image.width()) + "x" +
                         std::to_string(frame.image.height()));
  }
  Stopwatch clock;
  PipelineTimes times;
  const std::optional<int64_t> total = dataset.frames->frame_count();  // before reading on
  FrameReadAhead reader(&dataset, input, undistorter, stop);  // reads on from the second frame
  SkippedFrames skipped;
  PendingFrames pending(&reader, &skipped);
  if (have_frame) {
    reader.Undistort(&frame);
    pending.frames().push_back(std::move(frame));
  }
  size_t probe_frames = 0;
  std::optional<system::System::CarriedDepth> carried =
      RunProbe(options, stop, &pending, &probe_frames, &times);

  system::System slam(options, hooks.get());
  if (carried) slam.SetInitialDepth(std::move(carried->depth));
  RunOutputWriter writer(request.out_dir, request.config.output);
  slam.AddObserver(&writer);
  for (system::Observer* o : request.observers) slam.AddObserver(o);
  RsFrameKeeper rs_frame(options.timing.readout_s);  // one raw / rectified pair for the report
  const FeedCounts n = FeedAll(request, probe_frames, stop, &pending, &skipped, &slam, &writer,
                               &rs_frame, &outcome, total, &times);
  if (!outcome.interrupted) {
    outcome.error = reader.error();
    skipped.FlushBefore(INT64_MAX, &writer);
  }
  outcome.unreadable_frames = skipped.count();
  Stopwatch finish;
  slam.Finish();
  times.finish_s = finish.ElapsedSeconds();
  const std::string cache_error = slam.keyframes_spilled().error;
  if (!cache_error.empty()) {
    std::fprintf(stderr, "warning: old keyframes were kept in memory: %s\n", cache_error.c_str());
  }
  outcome.stats = slam.stats();
  outcome.wall_s = clock.ElapsedSeconds();
  outcome.frames_per_s = outcome.wall_s > 0 ? n.done / outcome.wall_s : 0.0;
  if (outcome.error.empty() && outcome.unreadable_frames > n.done) {
    outcome.error = "most frames could not be read (" + std::to_string(outcome.unreadable_frames) +
                    " of " + std::to_string(outcome.unreadable_frames + n.done) +
                    "); the first: " + skipped.first_error();
  }
  if (request.after_run) request.after_run(hooks.get());
  nlohmann::json extra = SummaryExtra(request, dataset, camera, outcome, probe_frames, carried);
  extra["input_frames"] = {{"colour", n.colour_frames}, {"bit_depth_16", n.wide_frames}};
  extra["pipeline_s"] = {{"read_decode", reader.decode_s()},
                         {"read_undistort", reader.undistort_s()},
                         {"read_wait", reader.wait_s()},
                         {"probe", times.probe_s},
                         {"feed", times.feed_s},
                         {"finish", times.finish_s}};
  writer.WriteFinal(slam, ConfigToJson(request.config), extra);
  rs_frame.Write(request.out_dir, slam.FrameTrajectory(), options.camera, options.timing);
  return outcome;
}

}  // namespace rsslam::app
