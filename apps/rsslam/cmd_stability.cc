#include "commands.h"

namespace rsslam::app {

void AddStabilityCommand(CLI::App& app, Action* action) {
  AddNotBuiltCommand(app, "stability", "Repeat runs and measure tracking stability", action);
}

}  // namespace rsslam::app
