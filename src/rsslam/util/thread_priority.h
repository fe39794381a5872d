// Lowering the scheduling priority of the calling thread only (not the process): the threaded
// runner's optimisation thread yields the cores to tracking and mapping (system/).
#pragma once

namespace rsslam {

// Raises the calling thread's nice value by `increment` (0..19; clamped at 19). Linux only (there
// each thread has its own nice value, setpriority(2)); elsewhere, or if the call fails, nothing
// changes: priority is a matter of speed, never of results. Returns whether it took effect.
bool LowerThisThreadPriority(int increment);

}  // namespace rsslam
