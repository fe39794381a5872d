#include "commands.h"

namespace rsslam::app {

void AddEvalCommand(CLI::App& app, Action* action) {
  AddNotBuiltCommand(app, "eval", "Compare trajectories (ATE, RPE, Hedborg error)", action);
}

}  // namespace rsslam::app
