#include "commands.h"

namespace rsslam::app {

void AddSimulateCommand(CLI::App& app, Action* action) {
  AddNotBuiltCommand(app, "simulate", "Render synthetic global- and rolling-shutter sequences", action);
}

}  // namespace rsslam::app
