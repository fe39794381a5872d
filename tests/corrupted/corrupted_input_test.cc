// Corrupted and odd inputs through the CLI. Every case starts from a small simulated sequence
// (rsslam simulate), breaks one thing and asserts the defined outcome:
//   - an error found when the dataset or calibration is opened: exit 2, one line
//     "rsslam: error: file:line: what" naming the file (and the line where there is one), and no
//     output folder written;
//   - an unreadable frame in the middle: exit 2, the same one-line error, and the outputs of the
//     frames before it (trajectory.txt, keyframes.txt, pointcloud.ply, summary.json) written and
//     readable, summary.json counting those frames and naming the error;
//   - input that is odd but readable (colour or 16-bit frames, all-black, all-white or noise
//     frames): exit 0, every frame counted in summary.json (tracked or lost with a reason), and
//     every written pose finite.
// The sequences are tiny (kFrames frames of kWidth x kHeight) to keep the suite fast.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rsslam/image/image_io.h"
#include "rsslam/io/ply.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

using testing::CliResult;
using testing::RunCli;

constexpr int kFrames = 30;
constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr int kFocal = 250;  // about the field of view of the simulator's 640 x 480 default

// The lines of the output that are errors; the CLI promises exactly one.
std::vector<std::string> ErrorLines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  std::string l;
  while (std::getline(in, l)) {
    if (l.rfind("rsslam: error: ", 0) == 0 || l.find("internal error") != std::string::npos ||
        l.find("terminate") != std::string::npos || l.find("Sanitizer") != std::string::npos)
      lines.push_back(l);
  }
  return lines;
}

// Exit 2 and one error line holding every one of `needles` (file names, "file:line").
void ExpectOneLineError(const CliResult& r, const std::vector<std::string>& needles) {
  EXPECT_EQ(r.exit_code, 2) << r.all();
  const std::vector<std::string> errors = ErrorLines(r.all());
  ASSERT_EQ(errors.size(), 1u) << r.all();
  for (const std::string& n : needles) EXPECT_NE(errors[0].find(n), std::string::npos) << errors[0];
}

// A fresh scratch folder with a clean simulated sequence in seq/ (the global-shutter copy).
struct Case {
  fs::path dir, seq, out;
};

Case MakeCase(const std::string& name, int frames = kFrames) {
  Case c;
  c.dir = testing::ScratchDir("corrupted_" + name);
  const CliResult r = RunCli(
      "simulate --texture procedural --preset slow --frames " + std::to_string(frames) +
      " --width " + std::to_string(kWidth) + " --height " + std::to_string(kHeight) + " --fx " +
      std::to_string(kFocal) + " --seed 5 --quiet --out " + (c.dir / "sim").string());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  c.seq = c.dir / "sim" / "gs";
  c.out = c.dir / "out";
  return c;
}

std::string RunArgs(const Case& c, const std::string& extra = "") {
  return "run --dataset " + c.seq.string() + " --out " + c.out.string() + " --quiet --seed 1 " +
         extra;
}

fs::path ImagePath(const Case& c, int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", k);
  return c.seq / "images" / name;
}

std::vector<std::string> ReadAllLines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  return lines;
}

void WriteAllLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p, std::ios::trunc);
  for (const std::string& l : lines) out << l << "\n";
}

// Replaces the first line of `p` holding `from` by the same line with `from` replaced by `to`;
// returns that 1-based line number.
int ReplaceInFile(const fs::path& p, const std::string& from, const std::string& to) {
  std::vector<std::string> lines = ReadAllLines(p);
  for (size_t i = 0; i < lines.size(); ++i) {
    const size_t at = lines[i].find(from);
    if (at == std::string::npos) continue;
    lines[i].replace(at, from.size(), to);
    WriteAllLines(p, lines);
    return static_cast<int>(i) + 1;
  }
  ADD_FAILURE() << "no '" << from << "' in " << p;
  return 0;
}

nlohmann::json ReadSummary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

// The run wrote all its files and they read back: summary.json counts `frames` frames, every
// frame is tracked or lost, trajectory.txt holds one finite pose per tracked frame (the reader
// rejects NaN / inf and non-increasing stamps), the point cloud parses.
void ExpectOutputsIntact(const fs::path& out, int64_t frames) {
  ASSERT_TRUE(fs::exists(out / "summary.json")) << out;
  const nlohmann::json s = ReadSummary(out);
  EXPECT_EQ(s["frames"].get<int64_t>(), frames);
  EXPECT_EQ(s["tracked"].get<int64_t>() + s["lost"].get<int64_t>(), frames);
  int64_t lost_by_reason = 0;
  for (const auto& kv : s["loss_reasons"].items()) lost_by_reason += kv.value().get<int64_t>();
  EXPECT_EQ(lost_by_reason, s["lost"].get<int64_t>());
  const int64_t tracked = s["tracked"].get<int64_t>();
  EXPECT_EQ(s["trajectory_lines"].get<int64_t>(), tracked);
  if (tracked > 0) {
    const TrajectoryFile t = ReadTumTrajectory((out / "trajectory.txt").string());
    EXPECT_EQ(static_cast<int64_t>(t.poses.size()), tracked);
  }
  if (s["keyframes"].get<int64_t>() > 0) {
    EXPECT_NO_THROW(ReadTumTrajectory((out / "keyframes.txt").string()));
  }
  EXPECT_NO_THROW(ReadPly((out / "pointcloud.ply").string()));
}

// --- errors found when the dataset is opened ----------------------------------------------

TEST(CorruptedInput, MissingImageListedInTimesTxtNamesTheLine) {
  const Case c = MakeCase("missing_image");
  fs::remove(ImagePath(c, 12));
  // times.txt line 13 lists frame 12 ("12 <t>").
  ExpectOneLineError(RunCli(RunArgs(c)), {"times.txt:13", "does not exist"});
  EXPECT_FALSE(fs::exists(c.out));
}

TEST(CorruptedInput, DuplicatedTimestampNamesTheLine) {
  const Case c = MakeCase("duplicated_stamp");
  std::vector<std::string> lines = ReadAllLines(c.seq / "times.txt");
  ASSERT_GT(lines.size(), 10u);
  // "9 t9" -> "9 t8": the stamp of line 10 repeats line 9's.
  const std::string t8 = lines[8].substr(lines[8].find(' ') + 1);
  lines[9] = "9 " + t8;
  WriteAllLines(c.seq / "times.txt", lines);
  ExpectOneLineError(RunCli(RunArgs(c)), {"times.txt:10", "duplicated"});
  EXPECT_FALSE(fs::exists(c.out));
}

TEST(CorruptedInput, DecreasingTimestampNamesTheLine) {
  const Case c = MakeCase("decreasing_stamp");
  std::vector<std::string> lines = ReadAllLines(c.seq / "times.txt");
  std::swap(lines[20], lines[21]);  // frames 20 and 21 listed out of order
  // Swapped lines also swap the indices, so the listing stays one line per image; the stamps go
  // backwards at line 22.
  WriteAllLines(c.seq / "times.txt", lines);
  ExpectOneLineError(RunCli(RunArgs(c)), {"times.txt:22"});
  EXPECT_FALSE(fs::exists(c.out));
}

TEST(CorruptedInput, NanAndInfInCalibrationNameTheLine) {
  const Case c = MakeCase("calib_nan_inf", 3);
  const std::string good = "[" + std::to_string(kFocal) + ",";  // "intrinsics: [250, 250, ...]"
  int k = 0;
  for (const std::string bad : {"nan", ".nan", "inf", ".inf", "-inf", "1e999"}) {
    // The calibration is edited in a copy of the dataset (the run reads seq/camera.yaml).
    const fs::path seq = c.dir / ("seq_" + std::to_string(k++));
    fs::copy(c.seq, seq, fs::copy_options::recursive);
    const int line = ReplaceInFile(seq / "camera.yaml", good, "[" + bad + ",");
    const fs::path out = c.dir / "out";
    ExpectOneLineError(
        RunCli("run --dataset " + seq.string() + " --out " + out.string() + " --quiet"),
        {"camera.yaml:" + std::to_string(line), "intrinsics"});
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

TEST(CorruptedInput, AbsurdFocalLengthsAreRejected) {
  const Case c = MakeCase("absurd_focal", 3);
  const std::string good = "[" + std::to_string(kFocal) + ",";
  int k = 0;
  for (const std::string fx : {"0", "1e9", "-300", "1e-300"}) {
    const fs::path seq = c.dir / ("seq_" + std::to_string(k++));
    fs::copy(c.seq, seq, fs::copy_options::recursive);
    const int line = ReplaceInFile(seq / "camera.yaml", good, "[" + fx + ",");
    const fs::path out = c.dir / "out";
    ExpectOneLineError(
        RunCli("run --dataset " + seq.string() + " --out " + out.string() + " --quiet"),
        {"camera.yaml:" + std::to_string(line), "focal"});
    EXPECT_FALSE(fs::exists(out)) << fx;
  }
}

// A readout is checked against the sequence's real frame interval (the median of its 30 fps
// timestamps) and the error blames where the value came from: the flag, or the file.
TEST(CorruptedInput, ReadoutLongerThanTheFrameIntervalIsRejected) {
  Case c = MakeCase("readout_too_long", 5);
  c.seq = c.dir / "sim" / "rs";
  // A 50 ms readout cannot fit in a 33 ms frame: the flag's fault, not the calibration's ...
  CliResult r = RunCli(RunArgs(c, "--readout 0.05 --rolling-shutter rectify"));
  ExpectOneLineError(r, {"--readout 0.05 s", "not shorter than the frame interval", "33.3 ms"});
  EXPECT_EQ(r.err.find("camera.yaml"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(c.out));
  ExpectOneLineError(RunCli(RunArgs(c, "--readout 2")), {"--readout"});
  EXPECT_FALSE(fs::exists(c.out));
  // ... a readout in the calibration (40 ms + 3.3 ms between frames is a consistent 23 Hz
  // camera for the file alone) is the file's, against the sequence's 30 fps ...
  ReplaceInFile(c.seq / "camera.yaml", "readout_time_s: 0.03", "readout_time_s: 0.04");
  r = RunCli(RunArgs(c, "--rolling-shutter rectify"));
  ExpectOneLineError(r, {(c.seq / "camera.yaml").string() + ": the readout time 40.0 ms",
                         "not shorter than the frame interval"});
  EXPECT_EQ(r.err.find("--readout"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(c.out));
  // ... and a flag that overrides it with a possible value is accepted.
  EXPECT_EQ(RunCli(RunArgs(c, "--rolling-shutter rectify --readout 0.02")).exit_code, 0);
  // A rate stated beside the readout is checked by the reader, at the line.
  const int line = ReplaceInFile(c.seq / "camera.yaml", "readout_time_s: 0.04",
                                 "readout_time_s: 0.05\n  frame_rate_hz: 30");
  ExpectOneLineError(RunCli(RunArgs(c)),
                     {"camera.yaml:" + std::to_string(line), "longer than the frame interval"});
}

TEST(CorruptedInput, EmptyDatasetIsAnError) {
  const fs::path dir = testing::ScratchDir("corrupted_empty_dataset");
  fs::create_directories(dir / "empty");
  ExpectOneLineError(RunCli("run --dataset " + (dir / "empty").string() + " --out " +
                            (dir / "out").string() + " --quiet"),
                     {"empty"});
  EXPECT_FALSE(fs::exists(dir / "out"));

  // A simulator layout with no frame at all: empty times.txt and images/.
  const Case c = MakeCase("empty_listing", 3);
  WriteAllLines(c.seq / "times.txt", {});
  for (int k = 0; k < 3; ++k) fs::remove(ImagePath(c, k));
  ExpectOneLineError(RunCli(RunArgs(c)), {c.seq.filename().string()});
  EXPECT_FALSE(fs::exists(c.out));
}

TEST(CorruptedInput, UnwritableOutputFolderIsAnError) {
  const Case c = MakeCase("unwritable_out", 3);
  // A regular file where the output folder's parent should be: no user can create it (root
  // included, unlike a chmod'ed folder).
  std::ofstream(c.dir / "a_file") << "x\n";
  const fs::path out = c.dir / "a_file" / "out";
  ExpectOneLineError(
      RunCli("run --dataset " + c.seq.string() + " --out " + out.string() + " --quiet"),
      {out.string()});
}

TEST(CorruptedInput, MissingCalibrationAsksForOne) {
  const Case c = MakeCase("missing_calibration", 3);
  fs::remove(c.seq / "camera.yaml");
  ExpectOneLineError(RunCli(RunArgs(c)), {"--calib"});
  EXPECT_FALSE(fs::exists(c.out));
  ExpectOneLineError(RunCli(RunArgs(c, "--calib " + (c.dir / "nowhere.yaml").string())),
                     {"nowhere.yaml", "cannot open"});
  EXPECT_FALSE(fs::exists(c.out));
}

TEST(CorruptedInput, CalibrationOfAnotherImageSizeIsAnError) {
  const Case c = MakeCase("calib_size", 5);
  ReplaceInFile(c.seq / "camera.yaml", "width: " + std::to_string(kWidth), "width: 640");
  ExpectOneLineError(RunCli(RunArgs(c)), {"000000.png", "camera.yaml", "640x240", "320x240"});
  EXPECT_FALSE(fs::exists(c.out));
}

// --- unreadable frames in the middle: the run stops there, earlier outputs are kept ----------

// The trajectory.txt lines of a run of the first `frames` frames of the intact sequence `c`
// (into out_clean/): what a run that can read only those frames should write. (The run's first
// frames depend on the frames after them through the two-pass bootstrap, whose probe runs up to
// 60 frames ahead, so the reference is the readable frames alone, not a longer run.)
std::vector<std::string> CleanTrajectory(const Case& c, int frames) {
  const fs::path out = c.dir / "out_clean";
  const CliResult r = RunCli("run --dataset " + c.seq.string() + " --out " + out.string() +
                             " --quiet --seed 1 --max-frames " + std::to_string(frames));
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return ReadAllLines(out / "trajectory.txt");
}

// Runs `c` with frame `bad` broken and --on-bad-frame stop, and checks the error names it, the
// frames before it were processed and their outputs are intact: trajectory.txt holds exactly the
// lines a run of the intact frames before it wrote (the runs are deterministic for a seed).
void ExpectStopsAtFrame(const Case& c, int bad, const std::vector<std::string>& clean,
                        const std::vector<std::string>& needles) {
  const CliResult r = RunCli(RunArgs(c, "--on-bad-frame stop"));
  ExpectOneLineError(r, needles);
  ExpectOutputsIntact(c.out, bad);
  const nlohmann::json s = ReadSummary(c.out);
  EXPECT_NE(s["read_error"].get<std::string>().find(ImagePath(c, bad).filename().string()),
            std::string::npos)
      << s["read_error"];
  const std::vector<std::string> lines = ReadAllLines(c.out / "trajectory.txt");
  const int64_t written = s["trajectory_lines"].get<int64_t>();
  ASSERT_EQ(static_cast<int64_t>(lines.size()), written + 1);  // + the header
  ASSERT_EQ(clean.size(), lines.size());
  EXPECT_GT(written, 0);
  for (size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i], clean[i]) << "line " << i + 1;
}

TEST(CorruptedInput, TruncatedPngWithStopEndsTheRunWithOutputsOfEarlierFramesIntact) {
  const Case c = MakeCase("truncated_png");
  const int bad = 17;
  const std::vector<std::string> clean = CleanTrajectory(c, bad);
  const auto size = fs::file_size(ImagePath(c, bad));
  fs::resize_file(ImagePath(c, bad), size / 2);
  ExpectStopsAtFrame(c, bad, clean, {"000017.png", "times.txt:18"});
}

TEST(CorruptedInput, ZeroBytePngWithStopEndsTheRunWithOutputsOfEarlierFramesIntact) {
  const Case c = MakeCase("zero_byte_png");
  const int bad = 11;
  const std::vector<std::string> clean = CleanTrajectory(c, bad);
  fs::resize_file(ImagePath(c, bad), 0);
  ExpectStopsAtFrame(c, bad, clean, {"000011.png", "times.txt:12"});
}

TEST(CorruptedInput, TextFileNamedPngWithStopEndsTheRun) {
  const Case c = MakeCase("text_png");
  const int bad = 9;
  const std::vector<std::string> clean = CleanTrajectory(c, bad);
  std::ofstream(ImagePath(c, bad), std::ios::trunc) << "this is not an image\n";
  ExpectStopsAtFrame(c, bad, clean, {"000009.png", "times.txt:10"});
}

TEST(CorruptedInput, ImageOfAnotherSizeMidSequenceWithStopEndsTheRun) {
  const Case c = MakeCase("other_size");
  const int bad = 14;
  const std::vector<std::string> clean = CleanTrajectory(c, bad);
  cv::Mat small(kHeight / 2, kWidth / 2, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite(ImagePath(c, bad).string(), small));
  ExpectStopsAtFrame(c, bad, clean,
                     {"000014.png", std::to_string(kWidth / 2) + "x" + std::to_string(kHeight / 2),
                      std::to_string(kWidth) + "x" + std::to_string(kHeight)});
}

// By default a bad frame is dropped: a warning naming its file, a frames.csv row marking it, and
// the run tracks across the gap to the end with every other frame written.
void ExpectSkipped(const Case& c, int bad, const std::string& file_needle) {
  const CliResult r = RunCli(RunArgs(c));
  ASSERT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(file_needle), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped"), std::string::npos) << r.err;
  const nlohmann::json s = ReadSummary(c.out);
  EXPECT_EQ(s["unreadable_frames"].get<int64_t>(), 1);
  EXPECT_EQ(s["frames"].get<int64_t>(), kFrames - 1);  // fed to the system
  EXPECT_EQ(s["lost"].get<int64_t>(), 0);
  EXPECT_EQ(s["trajectory_lines"].get<int64_t>(), kFrames - 1);
  const std::vector<std::string> rows = ReadAllLines(c.out / "frames.csv");
  ASSERT_EQ(static_cast<int>(rows.size()), kFrames + 1);  // header + one row per input frame
  const std::string prefix = std::to_string(bad) + ",";
  EXPECT_EQ(rows[bad + 1].rfind(prefix, 0), 0u) << rows[bad + 1];
  EXPECT_NE(rows[bad + 1].find(",unreadable,"), std::string::npos) << rows[bad + 1];
  EXPECT_NE(rows[bad + 2].find(",tracked,"), std::string::npos) << rows[bad + 2];
}

TEST(CorruptedInput, TruncatedPngMidSequenceIsSkipped) {
  const Case c = MakeCase("skip_truncated");
  fs::resize_file(ImagePath(c, 17), fs::file_size(ImagePath(c, 17)) / 2);
  ExpectSkipped(c, 17, "000017.png");
}

TEST(CorruptedInput, EmptyPngMidSequenceIsSkipped) {
  const Case c = MakeCase("skip_empty");
  fs::resize_file(ImagePath(c, 11), 0);
  ExpectSkipped(c, 11, "000011.png");
}

TEST(CorruptedInput, ImageOfAnotherSizeMidSequenceIsSkipped) {
  const Case c = MakeCase("skip_other_size");
  cv::Mat small(kHeight / 2, kWidth / 2, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite(ImagePath(c, 14).string(), small));
  ExpectSkipped(c, 14, "000014.png");
}

// Most frames unreadable: the run still ends, with a clear error and a non-zero exit.
TEST(CorruptedInput, MostFramesUnreadableIsAnError) {
  const Case c = MakeCase("mostly_unreadable");
  for (int k = 3; k < kFrames; ++k) fs::resize_file(ImagePath(c, k), 0);
  const CliResult r = RunCli(RunArgs(c));
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.err.find("most frames could not be read"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("000003.png"), std::string::npos) << r.err;
}

// --- odd but readable input: recovered, counted in summary.json -------------------------------

// The trajectory a clean run writes, to compare recovered runs with.
std::string TrajectoryBytes(const fs::path& out) {
  std::ifstream in(out / "trajectory.txt");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CorruptedInput, ColourAnd16BitFramesAmongGreyOnesAreConvertedAndCounted) {
  const Case c = MakeCase("colour_16bit");
  const CliResult clean = RunCli(RunArgs(c));
  ASSERT_EQ(clean.exit_code, 0) << clean.all();
  const std::string clean_trajectory = TrajectoryBytes(c.out);

  // Frame 8 as BGR with equal channels, frame 19 as 16-bit (v * 257): the same grey image after
  // conversion, so the run must give the same trajectory and count the two frames.
  const cv::Mat grey8 = cv::imread(ImagePath(c, 8).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(grey8.type(), CV_8UC1);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{grey8, grey8, grey8}, bgr);
  ASSERT_TRUE(cv::imwrite(ImagePath(c, 8).string(), bgr));
  const cv::Mat grey19 = cv::imread(ImagePath(c, 19).string(), cv::IMREAD_UNCHANGED);
  cv::Mat wide;
  grey19.convertTo(wide, CV_16UC1, 257.0);
  ASSERT_TRUE(cv::imwrite(ImagePath(c, 19).string(), wide));

  const fs::path out2 = c.dir / "out_converted";
  const CliResult r =
      RunCli("run --dataset " + c.seq.string() + " --out " + out2.string() + " --quiet --seed 1");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  ExpectOutputsIntact(out2, kFrames);
  const nlohmann::json s = ReadSummary(out2);
  EXPECT_EQ(s["input_frames"]["colour"].get<int64_t>(), 1);
  EXPECT_EQ(s["input_frames"]["bit_depth_16"].get<int64_t>(), 1);
  EXPECT_EQ(TrajectoryBytes(out2), clean_trajectory);
}

// Replaces frames [first, last) by images made by `make(k)` (8-bit grey).
template <typename Make>
void ReplaceFrames(const Case& c, int first, int last, Make make) {
  for (int k = first; k < last; ++k) ASSERT_TRUE(cv::imwrite(ImagePath(c, k).string(), make(k)));
}

// A textureless or meaningless stretch: every frame is still counted, lost ones with a reason,
// and the poses written are finite.
nlohmann::json ExpectCountedRun(const Case& c) {
  const CliResult r = RunCli(RunArgs(c));
  EXPECT_EQ(r.exit_code, 0) << r.all();
  EXPECT_TRUE(ErrorLines(r.all()).empty()) << r.all();
  ExpectOutputsIntact(c.out, kFrames);
  return ReadSummary(c.out);
}

int64_t LostFor(const nlohmann::json& summary, const std::string& reason) {
  const auto& reasons = summary["loss_reasons"];
  return reasons.contains(reason) ? reasons[reason].get<int64_t>() : 0;
}

TEST(CorruptedInput, AllBlackAndAllWhiteSequencesAreLostWithNoTexture) {
  for (const int value : {0, 255}) {
    const Case c = MakeCase("flat_" + std::to_string(value));
    ReplaceFrames(c, 0, kFrames,
                  [&](int) { return cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(value)); });
    // Nothing to track or to build a map from: no pose is written, every frame says why.
    const nlohmann::json s = ExpectCountedRun(c);
    EXPECT_EQ(s["tracked"].get<int64_t>(), 0) << value;
    EXPECT_EQ(LostFor(s, "no texture"), kFrames) << value;
    EXPECT_EQ(s["keyframes"].get<int64_t>(), 0) << value;
  }
}

TEST(CorruptedInput, FlatFramesMidSequenceAreLostAndTheRunRecovers) {
  const Case c = MakeCase("flat_middle");
  const int first = 10, last = 16;
  ReplaceFrames(c, first, last, [](int k) {
    return cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(k % 2 ? 0 : 255));
  });
  const nlohmann::json s = ExpectCountedRun(c);
  EXPECT_EQ(LostFor(s, "no texture"), last - first);
  // The flat frames wrote no pose; the frames before them all did.
  const TrajectoryFile t = ReadTumTrajectory((c.out / "trajectory.txt").string());
  const TrajectoryFile gt = ReadTumTrajectory((c.seq / "groundtruth.txt").string());
  int before = 0;
  for (const StampedPose& p : t.poses) {
    for (int k = first; k < last; ++k) EXPECT_GT(std::abs(p.t - gt.poses[k].t), 1e-6) << k;
    before += p.t < gt.poses[first].t;
  }
  EXPECT_EQ(before, first);
  // After the gap, tracking resumes (relocalised against the map of the first frames).
  EXPECT_GT(static_cast<int64_t>(t.poses.size()), first);
}

TEST(CorruptedInput, RandomNoiseFramesAreCountedAndGiveFinitePoses) {
  const Case c = MakeCase("noise");
  std::mt19937 rng(11);
  ReplaceFrames(c, 0, kFrames, [&](int) {
    cv::Mat m(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) m.at<uint8_t>(y, x) = static_cast<uint8_t>(rng() & 255);
    return m;
  });
  // Noise has gradient everywhere, so it is tracked or lost, but nothing is written that is not
  // a finite pose (ExpectOutputsIntact reads every line back).
  ExpectCountedRun(c);
}

// --- ground truth with NaN / inf: eval names the line -----------------------------------------

TEST(CorruptedInput, NanAndInfInGroundTruthNameTheLine) {
  const Case c = MakeCase("gt_nan", 5);
  const fs::path gt = c.seq / "groundtruth.txt";
  int k = 0;
  for (const std::string bad : {"nan", "inf", "-inf", "1e999"}) {
    const fs::path broken = c.dir / ("groundtruth_" + std::to_string(k++) + ".txt");
    std::vector<std::string> lines = ReadAllLines(gt);
    int line = 0, poses = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].empty() || lines[i][0] == '#' || ++poses < 3) continue;
      // The third pose's tx becomes `bad`.
      std::istringstream f(lines[i]);
      std::string t, tx, rest;
      f >> t >> tx;
      std::getline(f, rest);
      lines[i] = t + " " + bad + rest;
      line = static_cast<int>(i) + 1;
      break;
    }
    ASSERT_GT(line, 0);
    WriteAllLines(broken, lines);
    // As the reference and as the estimate.
    ExpectOneLineError(RunCli("eval --gt " + broken.string() + " --est " + gt.string()),
                       {broken.filename().string() + ":" + std::to_string(line), "tx"});
    ExpectOneLineError(RunCli("eval --gt " + gt.string() + " --est " + broken.string()),
                       {broken.filename().string() + ":" + std::to_string(line), "tx"});
  }
}

}  // namespace
}  // namespace rsslam
