// Runs the built rsslam CLI from a test and captures what it printed, plus small file readers
// the end-to-end tests share. Tests run in parallel (one process per TEST), so the capture
// files are named after the process.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/test_paths.h"

namespace rsslam::testing {

struct CliResult {
  int exit_code = -1;  // the process' exit status; −1 if it did not exit normally
  std::string out;     // standard output
  std::string err;     // standard error
  // Both streams, for failure messages and searches that do not care which.
  std::string all() const { return out + err; }
};

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// `args` is passed to the shell as written (quote paths with spaces).
inline CliResult RunCli(const std::string& args) {
  const std::filesystem::path dir = RSSLAM_TEST_TMP;
  std::filesystem::create_directories(dir);
  const std::string tag = std::to_string(getpid());
  const std::filesystem::path out = dir / ("cli_stdout_" + tag + ".txt");
  const std::filesystem::path err = dir / ("cli_stderr_" + tag + ".txt");
  const std::string cmd = "'" + CliPath().string() + "' " + args + " > '" + out.string() +
                          "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

// The exit code, with everything printed (standard output, then standard error) in `*output`.
inline int RunCli(const std::string& args, std::string* output) {
  const CliResult r = RunCli(args);
  if (output) *output = r.all();
  return r.exit_code;
}

}  // namespace rsslam::testing
