// rsslam: monocular semi-dense direct SLAM for rolling-shutter cameras.
#include <csignal>
#include <iostream>

#include "commands.h"
#include "rsslam/util/error.h"

namespace rsslam::app {

void AddNotBuiltCommand(CLI::App& app, const std::string& name, const std::string& description,
                        Action* action) {
  CLI::App* sub = app.add_subcommand(name, description + " [not built yet]");
  sub->allow_extras();
  sub->callback([name, action] {
    *action = [name] {
      std::cerr << "rsslam " << name << ": not built yet in this version of rsslam\n";
      return 1;
    };
  });
}

}  // namespace rsslam::app

int main(int argc, char** argv) {
  using namespace rsslam::app;
  CLI::App app{
      "rsslam: monocular semi-dense direct SLAM (LSD-SLAM family) for rolling-shutter cameras"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rsslam 0.1.0"));
  Action action;
  AddRunCommand(app, &action);
  AddSimulateCommand(app, &action);
  AddEvalCommand(app, &action);
  AddStabilityCommand(app, &action);
  AddDemoCommand(app, &action);
  AddRectifyCommand(app, &action);
  AddCalibrateReadoutCommand(app, &action);
  AddLabCommand(app, &action);
  AddViewCommand(app, &action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const rsslam::InputError& e) {
    std::cerr << "rsslam: error: " << e.what() << "\n";
    return 2;
  }
  if (!action) {
    std::cerr << "rsslam: nothing to do\n";
    return 1;
  }
  try {
    return action();
  } catch (const rsslam::InputError& e) {
    std::cerr << "rsslam: error: " << e.what() << "\n";
    return 2;
  } catch (const rsslam::InternalError& e) {
    std::cerr << "rsslam: internal error (please report): " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "rsslam: error: " << e.what() << "\n";
    return 2;
  }
}
