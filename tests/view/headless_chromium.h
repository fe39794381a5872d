// A real browser for the report tests: Debian's headless Chromium driven over the DevTools
// protocol through a pair of pipes (--remote-debugging-pipe: commands on the browser's fd 3,
// answers and events on its fd 4, each message a JSON text ended by '\0'). No network, no
// WebSocket, no extra package: the test talks to the browser the way DevTools does.
//
// WebGL without a GPU goes through SwiftShader (--use-angle=swiftshader
// --enable-unsafe-swiftshader; without the latter Chromium deprecates the software fallback).
// Console errors, uncaught exceptions and failed loads are collected from the Runtime and Log
// domains while the page lives.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace rsslam::testing {

class HeadlessChromium {
 public:
  // The browser binary (RSSLAM_CHROMIUM, else chromium / chromium-browser / google-chrome on the
  // PATH); empty when there is none.
  static std::string Find();

  // Starts the browser with a fresh profile in `profile_dir` and opens one page of
  // width x height CSS pixels. Throws std::runtime_error when it does not come up.
  HeadlessChromium(const std::string& binary, const std::string& profile_dir, int width,
                   int height);
  ~HeadlessChromium();
  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  // Loads `url` and waits for its load event.
  void Navigate(const std::string& url);
  // Evaluates a JavaScript expression in the page and returns its value (promises awaited);
  // throws with the exception text when it throws.
  nlohmann::json Evaluate(const std::string& expression);
  // Polls `expression` until it is true; false after `timeout`.
  bool WaitFor(const std::string& expression, std::chrono::milliseconds timeout);
  // A PNG of the viewport.
  std::string ScreenshotPng();

  // Every console error, uncaught exception and failed resource load seen so far.
  const std::vector<std::string>& errors() const { return errors_; }
  // Every console message seen so far, "level: text" (for failure output).
  const std::vector<std::string>& console() const { return console_; }

 private:
  nlohmann::json Call(const std::string& method, const nlohmann::json& params, bool on_page = true);
  nlohmann::json ReadMessage(std::chrono::milliseconds timeout);
  void HandleEvent(const nlohmann::json& message);
  void Send(const nlohmann::json& message);

  pid_t pid_ = -1;
  int to_browser_ = -1, from_browser_ = -1;
  std::string buffer_;
  int next_id_ = 1;
  std::string session_;
  bool loaded_ = false;
  std::vector<std::string> errors_, console_;
};

// Decodes base64 (the screenshot's encoding).
std::string DecodeBase64(const std::string& text);

}  // namespace rsslam::testing
