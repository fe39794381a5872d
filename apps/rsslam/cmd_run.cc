#include "commands.h"

namespace rsslam::app {

void AddRunCommand(CLI::App& app, Action* action) {
  AddNotBuiltCommand(app, "run", "Run SLAM on a dataset", action);
}

}  // namespace rsslam::app
