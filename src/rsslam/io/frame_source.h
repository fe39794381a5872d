// Frame sources: a dataset's images, one at a time, with the exposure time of their first row.
//
// A FrameSource never holds the whole sequence: listed sources keep only the list of files and
// decode one image per Next(); the video source decodes from the container as it goes.
// Errors are InputError "file:line: what":
//   - at open (when the source is made): everything that can be known from the listing alone
//     (malformed or non-increasing lines, listed images that do not exist, no images at all,
//     options that select nothing);
//   - at read (Next()): an image that cannot be decoded (truncated, zero bytes, not an image) and
//     an image whose size differs from the first frame's (naming both files and both sizes).
// Colour and 16-bit files are accepted and converted to grey in [0, 255] (DatasetFrame keeps what
// the file held so a caller can count such frames).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/image/image.h"
#include "rsslam/util/error.h"

namespace rsslam {

struct DatasetFrame {
  int64_t index = 0;         // 0, 1, 2, ... in the order this source yields frames
  int64_t source_index = 0;  // position in the full listing (before start / stride)
  double t_s = 0.0;          // exposure time of the first row, seconds
  ImageF image;              // grey, [0, 255]
  std::string path;          // image file (or the video file)
  double exposure_ms = -1;   // from TUM monoVO times.txt; -1 when unknown
  int channels = 1;          // as stored in the file
  int bit_depth = 8;         // as stored in the file
};

// Which part of a sequence to yield: listing positions start_index, start_index + stride, ...
struct FrameSelection {
  int64_t start_index = 0;  // first listing position to yield (0 = the first frame)
  int64_t max_frames = -1;  // at most this many frames; -1 = no limit
  int64_t stride = 1;       // yield every stride-th frame (1 = all)
  void Check() const;       // throws InputError
};

// A listed frame that cannot be used (unreadable, empty, of another size than the first): the
// source has moved past it, so the caller may skip it and read on.
class BadFrameError : public InputError {
 public:
  BadFrameError(const InputError& e, int64_t index, int64_t source_index, double t_s)
      : InputError(e), index(index), source_index(source_index), t_s(t_s) {}
  int64_t index;         // as DatasetFrame::index
  int64_t source_index;  // as DatasetFrame::source_index
  double t_s;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Decodes the next frame into `frame`; false at the end of the sequence. BadFrameError for a
  // frame that cannot be used (the next call goes on with the one after it).
  virtual bool Next(DatasetFrame* frame) = 0;
  // How many frames Next() yields in total (after the selection): exact for listed sources; for
  // video the container's count, which some codecs only estimate; nullopt when unknown.
  virtual std::optional<int64_t> frame_count() const = 0;
  // The camera's frame interval: the median of the intervals between consecutive frames of the
  // whole listing (before the selection, so a stride does not lengthen it), or of the video's
  // timestamps; 0 when unknown (a single frame). A readout time must be shorter (eq. 2.6).
  virtual double median_frame_interval_s() const = 0;
};

// The median interval between consecutive times (sorted increasing); 0 for fewer than two.
double MedianInterval(const std::vector<double>& times_s);

// One image of a listed sequence; `listing_file`/`listing_line` name where it was listed (empty/0
// for an image folder without times.txt) so errors at read time can point back at the listing.
struct ListedImage {
  std::string path;
  double t_s = 0.0;
  double exposure_ms = -1;
  std::string listing_file;
  int listing_line = 0;
};

// A source over an explicit list (already validated: existing files, increasing times). The
// selection is applied here; InputError if it selects no frame.
std::unique_ptr<FrameSource> MakeListedFrameSource(std::vector<ListedImage> images,
                                                   const FrameSelection& selection);

// How a video's frames are timed: by default t_i = i / fps of the container.
struct VideoTiming {
  double fps = 0.0;  // > 0: the frame rate to use instead of the container's (which may be wrong)
  // A file of one timestamp per frame (seconds, first-row exposure, strictly increasing): the
  // times.txt layouts of io/dataset_lists.h, "t" or "index t [exposure_ms]" with the indices
  // 0, 1, 2, ... in order. Frame i gets line i's time; a video with more frames than the file
  // lists is an error at the first unlisted frame. Excludes `fps`.
  std::string timestamps_path;
};

// A video file through OpenCV's videoio (FFmpeg backend, else OpenCV's MJPEG reader), timed by
// `timing`. InputError if it cannot be opened, has no frame rate and none was given, or the
// timestamps file is malformed.
std::unique_ptr<FrameSource> MakeVideoFrameSource(const std::string& path,
                                                  const FrameSelection& selection,
                                                  const VideoTiming& timing = {});

}  // namespace rsslam
