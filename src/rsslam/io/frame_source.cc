#include "rsslam/io/frame_source.h"

#include <algorithm>
#include <utility>

#include "rsslam/image/image_io.h"
#include "rsslam/util/error.h"

namespace rsslam {

void FrameSelection::Check() const {
  if (start_index < 0) {
    throw InputError("", 0, "expected a start index >= 0, found " + std::to_string(start_index));
  }
  if (stride < 1)
    throw InputError("", 0, "expected a stride >= 1, found " + std::to_string(stride));
  if (max_frames < -1 || max_frames == 0) {
    throw InputError(
        "", 0, "expected max frames >= 1 (or -1 for all), found " + std::to_string(max_frames));
  }
}

double MedianInterval(const std::vector<double>& times_s) {
  if (times_s.size() < 2) return 0.0;
  std::vector<double> d;
  for (size_t i = 1; i < times_s.size(); ++i) d.push_back(times_s[i] - times_s[i - 1]);
  const size_t mid = d.size() / 2;
  std::nth_element(d.begin(), d.begin() + mid, d.end());
  if (d.size() % 2 == 1) return d[mid];
  return 0.5 * (d[mid] + *std::max_element(d.begin(), d.begin() + mid));
}

namespace {

std::string SizeText(const ImageF& img) {
  return std::to_string(img.width()) + "x" + std::to_string(img.height());
}

class ListedFrameSource : public FrameSource {
 public:
  ListedFrameSource(std::vector<ListedImage> images, const FrameSelection& sel)
      : images_(std::move(images)), selection_(sel) {
    selection_.Check();
    const int64_t n = static_cast<int64_t>(images_.size());
    if (selection_.start_index >= n) {
      throw InputError(images_.empty() ? "" : images_.front().listing_file, 0,
                       "the start index " + std::to_string(selection_.start_index) +
                           " selects no frame: the sequence has " + std::to_string(n) + " frames");
    }
    count_ = (n - selection_.start_index + selection_.stride - 1) / selection_.stride;
    if (selection_.max_frames > 0 && selection_.max_frames < count_) count_ = selection_.max_frames;
    std::vector<double> times;
    for (const ListedImage& li : images_) times.push_back(li.t_s);
    median_interval_s_ = MedianInterval(times);
  }

  bool Next(DatasetFrame* frame) override {
    if (yielded_ >= count_) return false;
    const int64_t source_index = selection_.start_index + yielded_ * selection_.stride;
    const ListedImage& li = images_[source_index];
    const int64_t index = yielded_++;  // a bad frame is passed over too
    LoadedImage loaded;
    try {
      loaded = LoadImageGrey(li.path);
    } catch (const InputError& e) {
      if (li.listing_file.empty()) throw BadFrameError(e, index, source_index, li.t_s);
      // Say where the image was listed too: the listing is what the user edits.
      std::string what = e.what();
      const std::string prefix = e.file() + ": ";
      if (what.compare(0, prefix.size(), prefix) == 0) what = what.substr(prefix.size());
      throw BadFrameError(InputError(e.file(), e.line(),
                                     what + " (listed at " + li.listing_file + ":" +
                                         std::to_string(li.listing_line) + ")"),
                          index, source_index, li.t_s);
    }
    if (first_path_.empty()) {
      first_path_ = li.path;
      first_width_ = loaded.grey.width();
      first_height_ = loaded.grey.height();
    } else if (loaded.grey.width() != first_width_ || loaded.grey.height() != first_height_) {
      std::string where = li.listing_file.empty() ? std::string()
                                                  : " (listed at " + li.listing_file + ":" +
                                                        std::to_string(li.listing_line) + ")";
      throw BadFrameError(InputError(li.path, 0,
                                     "expected an image of " + std::to_string(first_width_) + "x" +
                                         std::to_string(first_height_) + " as the first frame " +
                                         first_path_ + ", found " + SizeText(loaded.grey) + where),
                          index, source_index, li.t_s);
    }
    frame->index = index;
    frame->source_index = source_index;
    frame->t_s = li.t_s;
    frame->image = std::move(loaded.grey);
    frame->path = li.path;
    frame->exposure_ms = li.exposure_ms;
    frame->channels = loaded.channels;
    frame->bit_depth = loaded.bit_depth;
    return true;
  }

  std::optional<int64_t> frame_count() const override { return count_; }
  double median_frame_interval_s() const override { return median_interval_s_; }

 private:
  std::vector<ListedImage> images_;
  double median_interval_s_ = 0.0;
  FrameSelection selection_;
  int64_t count_ = 0;
  int64_t yielded_ = 0;
  std::string first_path_;
  int first_width_ = 0, first_height_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> MakeListedFrameSource(std::vector<ListedImage> images,
                                                   const FrameSelection& selection) {
  return std::make_unique<ListedFrameSource>(std::move(images), selection);
}

}  // namespace rsslam
