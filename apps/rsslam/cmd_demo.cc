#include "commands.h"

namespace rsslam::app {

void AddDemoCommand(CLI::App& app, Action* action) {
  AddNotBuiltCommand(app, "demo", "The whole comparison on a built-in synthetic sequence", action);
}

}  // namespace rsslam::app
