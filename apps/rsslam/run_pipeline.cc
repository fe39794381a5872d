#include "run_pipeline.h"

#include <cstdint>
#include <cstdio>
#include <deque>
#include <optional>
#include <utility>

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

// Reads the dataset's frames: the next one, skipping those that cannot be read (with a
// warning; their frames.csv rows are written in index order, FlushBefore) unless the input
// says stop.
class FrameReader {
 public:
  FrameReader(Dataset* dataset, const InputOptions& input, RunOutcome* outcome)
      : dataset_(dataset), input_(input), outcome_(outcome) {}

  bool Next(DatasetFrame* frame) {
    while (outcome_->error.empty()) {
      try {
        return dataset_->frames->Next(frame);
      } catch (const BadFrameError& e) {
        if (input_.on_bad_frame == BadFrame::kStop) {
          outcome_->error = e.what();
          return false;
        }
        std::fprintf(stderr, "rsslam: warning: %s (frame %lld skipped)\n", e.what(),
                     static_cast<long long>(e.source_index));
        skipped_.push_back({e.source_index, e.t_s, e.what()});
        if (first_error_.empty()) first_error_ = e.what();
        ++outcome_->unreadable_frames;
      } catch (const InputError& e) {
        outcome_->error = e.what();  // not a frame of its own (e.g. the video stream broke)
        return false;
      }
    }
    return false;
  }
  // The rows of the skipped frames before `index` (all: the end).
  void FlushBefore(int64_t index, RunOutputWriter* writer) {
    while (!skipped_.empty() && skipped_.front().index < index) {
      writer->OnBadFrame(skipped_.front().index, skipped_.front().t_s, skipped_.front().reason);
      skipped_.pop_front();
    }
  }
  const std::string& first_error() const { return first_error_; }

 private:
  struct Skipped {
    int64_t index;
    double t_s;
    std::string reason;
  };
  Dataset* dataset_;
  const InputOptions& input_;
  RunOutcome* outcome_;
  std::deque<Skipped> skipped_;
  std::string first_error_;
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
  const system::SystemOptions& options = camera.options;
  const Undistorter undistorter = calib.MakeUndistorter();
  std::unique_ptr<system::ExperimentHooks> hooks;
  if (request.make_hooks) hooks = request.make_hooks(options);

  RunOutcome outcome;
  FrameReader reader(&dataset, input, &outcome);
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
  ImageF undistorted;
  const auto Undistorted = [&](const DatasetFrame& f) -> const ImageF& {
    if (undistorter.is_identity()) return f.image;
    undistorter.Undistort(f.image, &undistorted);
    return undistorted;
  };
  // Frames read and not yet given to the run.
  std::deque<DatasetFrame> pending;
  const auto ReadNext = [&] {
    DatasetFrame next;
    if (!reader.Next(&next)) return false;
    pending.push_back(std::move(next));
    return true;
  };
  if (have_frame) pending.push_back(std::move(frame));

  // Two-pass bootstrap (system/bootstrap_replay.h): the first frames go to a probe and are kept;
  // the run starts from the probe's depth and takes them again before reading on.
  std::optional<system::System::CarriedDepth> carried;
  size_t probe_frames = 0;
  if (options.bootstrap.replay_frames > 0 && !pending.empty()) {
    system::BootstrapProbe probe(options);
    while (
        !(stop && stop->load()) &&
        probe.Feed(pending.back().source_index, pending.back().t_s, Undistorted(pending.back())) &&
        ReadNext()) {
    }
    probe_frames = static_cast<size_t>(probe.frames());
    carried = probe.Result();
  }

  system::System slam(options, hooks.get());
  if (carried) slam.SetInitialDepth(std::move(carried->depth));
  RunOutputWriter writer(request.out_dir);
  slam.AddObserver(&writer);
  for (system::Observer* o : request.observers) slam.AddObserver(o);

  const auto total = dataset.frames->frame_count();
  Progress progress("frames", total ? static_cast<long>(*total) : 0,
                    request.quiet ? Progress::Mode::kQuiet : Progress::Mode::kAuto);
  int64_t done = 0;
  int64_t colour_frames = 0, wide_frames = 0;        // converted to 8-bit grey on reading
  RsFrameKeeper rs_frame(options.timing.readout_s);  // one raw / rectified pair for the report
  while (!pending.empty()) {
    const bool probed = static_cast<size_t>(done) < probe_frames;
    if (!probed && stop && stop->load()) {
      outcome.interrupted = true;
      break;
    }
    const DatasetFrame f = std::move(pending.front());
    pending.pop_front();
    colour_frames += f.channels > 1;
    wide_frames += f.bit_depth > 8;
    // The dataset's own frame index (its listing position), so that --start N numbers the
    // frames as the dataset does.
    reader.FlushBefore(f.source_index, &writer);
    const ImageF& image = Undistorted(f);
    const system::FrameResult r = slam.Feed(f.source_index, f.t_s, image);
    rs_frame.Offer(r, image);
    ++done;
    progress.Update(done, r.tracked() ? std::string("kf ") + std::to_string(r.keyframe_id)
                                      : std::string("LOST ") + r.loss_reason);
    if (pending.empty() && outcome.error.empty()) ReadNext();
  }
  if (stop && stop->load()) outcome.interrupted = true;
  if (!outcome.interrupted) reader.FlushBefore(INT64_MAX, &writer);
  slam.Finish();
  outcome.stats = slam.stats();
  outcome.wall_s = clock.ElapsedSeconds();
  outcome.frames_per_s = outcome.wall_s > 0 ? done / outcome.wall_s : 0.0;
  progress.Finish(outcome.interrupted ? "interrupted" : "done");
  if (outcome.error.empty() && outcome.unreadable_frames > done) {
    outcome.error = "most frames could not be read (" + std::to_string(outcome.unreadable_frames) +
                    " of " + std::to_string(outcome.unreadable_frames + done) +
                    "); the first: " + reader.first_error();
  }
  if (request.after_run) request.after_run(hooks.get());
  nlohmann::json extra = SummaryExtra(request, dataset, camera, outcome, probe_frames, carried);
  extra["input_frames"] = {{"colour", colour_frames}, {"bit_depth_16", wide_frames}};
  writer.WriteFinal(slam, ConfigToJson(request.config), extra);
  rs_frame.Write(request.out_dir, slam.FrameTrajectory(), options.camera, options.timing);
  return outcome;
}

}  // namespace rsslam::app
