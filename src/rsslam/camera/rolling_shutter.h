// Rolling-shutter timing of a camera (DESIGN.md §4; thesis eqs. 2.5, 2.6, 3.3, 3.4).
// t_r is the readout time of the WHOLE frame (Kalibr's line_delay × height, VINS's
// rolling_shutter_tr); t_d the inter-frame delay; 1/f = t_r + t_d (eq. 2.6). The thesis mixes a
// per-row and a per-frame t_r; we use per-frame everywhere.
#pragma once

#include <string>

namespace rsslam {

enum class RowOrder { kTopToBottom, kBottomToTop };

struct RollingShutterTiming {
  double readout_s = 0.0;            // t_r; 0 means global shutter
  double inter_frame_delay_s = 0.0;  // t_d; optional (0 when unknown)
  RowOrder row_order = RowOrder::kTopToBottom;

  bool is_global_shutter() const { return readout_s == 0.0; }

  // Exposure time of image row `row` of `height`, for a frame whose first exposed row is at
  // `t_first_row_s` (eq. 3.4 with a per-frame t_r).
  double RowTime(double t_first_row_s, double row, int height) const {
    const double r = row_order == RowOrder::kTopToBottom ? row : (height - 1 - row);
    return t_first_row_s + (r / height) * readout_s;
  }

  // Empty if consistent, else what is wrong (readout negative or NaN, longer than the frame
  // interval when the frame rate is known).
  std::string Problem(double frame_interval_s = 0.0) const {
    if (!(readout_s >= 0.0) || readout_s > 1.0) return "readout time must be in [0, 1] s";
    if (!(inter_frame_delay_s >= 0.0)) return "inter-frame delay must be >= 0";
    if (frame_interval_s > 0.0 && readout_s > frame_interval_s * (1.0 + 1e-9))
      return "readout time is longer than the frame interval";
    return "";
  }
};

}  // namespace rsslam
