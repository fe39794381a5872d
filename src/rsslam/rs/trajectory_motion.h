// Intra-frame motion from a trajectory (ground truth or an earlier estimate): what `rsslam
// rectify` and the known-motion experiments of the system rectify with.
//
// A trajectory holds camera-to-world poses at discrete times (TUM files: one per frame, or the
// simulator's 1 kHz ground truth). Between two samples the pose follows SLERP on rotation and a
// straight line on the camera centre (the same model as IntraFrameMotion); before the first and
// after the last sample the nearest segment is extrapolated, which covers the last frame's
// readout when the trajectory has a pose per frame only.
#pragma once

#include "rsslam/geometry/trajectory.h"
#include "rsslam/rs/motion.h"

namespace rsslam::rs {

// T_w_c at time t_s. The trajectory must hold at least one pose, in increasing time order.
SE3 PoseAt(const Trajectory& T_w_c, double t_s);

// The motion over [t_first_row_s, t_last_row_s] (t_last > t_first): the two end poses from
// PoseAt, interpolated between them. The reference frame is the world (T_ref_c = T_w_c).
IntraFrameMotion MotionFromTrajectory(const Trajectory& T_w_c, double t_first_row_s,
                                      double t_last_row_s);

}  // namespace rsslam::rs
