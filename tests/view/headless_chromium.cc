#include "view/headless_chromium.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace rsslam::testing {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

bool Executable(const std::string& path) {
  return !path.empty() && access(path.c_str(), X_OK) == 0;
}

std::string OnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string dirs = path;
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? end : end - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (Executable(candidate)) return candidate;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

// The text of a console call's arguments, as DevTools prints them.
std::string ArgsText(const nlohmann::json& args) {
  std::string text;
  for (const auto& a : args) {
    if (!text.empty()) text += ' ';
    if (a.contains("value")) {
      text += a["value"].is_string() ? a["value"].get<std::string>() : a["value"].dump();
    } else if (a.contains("description")) {
      text += a["description"].get<std::string>();
    } else {
      text += a.value("type", std::string("?"));
    }
  }
  return text;
}

}  // namespace

std::string HeadlessChromium::Find() {
  if (const char* env = std::getenv("RSSLAM_CHROMIUM")) return Executable(env) ? env : "";
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string found = OnPath(name);
    if (!found.empty()) return found;
  }
  return "";
}

HeadlessChromium::HeadlessChromium(const std::string& binary, const std::string& profile_dir,
                                   int width, int height) {
  // A browser that dies must not take the test with it through SIGPIPE on the command pipe.
  signal(SIGPIPE, SIG_IGN);
  std::filesystem::create_directories(profile_dir);
  int commands[2], answers[2];
  if (pipe2(commands, O_CLOEXEC) != 0 || pipe2(answers, O_CLOEXEC) != 0)
    throw std::runtime_error("pipe failed");
  const std::string log = profile_dir + "/browser.log";
  const std::vector<std::string> args = {
      binary,
      "--headless",
      "--no-sandbox",  // tests run as root in CI
      "--disable-gpu",
      "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader",
      "--disable-quic",
      "--no-first-run",
      "--no-default-browser-check",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--disable-extensions",
      "--mute-audio",
      "--hide-scrollbars",
      "--user-data-dir=" + profile_dir,
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      "--remote-debugging-pipe",
      "about:blank"};
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    // The browser reads commands on fd 3 and writes answers on fd 4. Moved above 10 first, so
    // that neither dup2 lands on the other pipe's end or on itself (dup2 onto the same fd would
    // keep CLOEXEC).
    const int in = fcntl(commands[0], F_DUPFD, 10), answer = fcntl(answers[1], F_DUPFD, 10);
    dup2(in, 3);
    dup2(answer, 4);
    close(in);
    close(answer);
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) {
      dup2(out, 1);
      dup2(out, 2);
    }
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(commands[0]);
  close(answers[1]);
  to_browser_ = commands[1];
  from_browser_ = answers[0];
  const nlohmann::json target = Call("Target.createTarget", {{"url", "about:blank"}}, false);
  const nlohmann::json attached =
      Call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}}, false);
  session_ = attached["sessionId"].get<std::string>();
  Call("Runtime.enable", nlohmann::json::object());
  Call("Log.enable", nlohmann::json::object());
  Call("Page.enable", nlohmann::json::object());
  Call("Emulation.setDeviceMetricsOverride",
       {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
}

HeadlessChromium::~HeadlessChromium() {
  if (pid_ <= 0) return;
  try {
    Send({{"id", next_id_++}, {"method", "Browser.close"}, {"params", nlohmann::json::object()}});
  } catch (const std::exception&) {
  }
  close(to_browser_);
  close(from_browser_);
  // Give it a few seconds to exit, then end it (only this child).
  const auto deadline = Clock::now() + milliseconds(5000);
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) == 0) {
    if (Clock::now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
}

void HeadlessChromium::Send(const nlohmann::json& message) {
  const std::string text = message.dump() + std::string(1, '\0');
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(to_browser_, text.data() + done, text.size() - done);
    if (n <= 0) throw std::runtime_error("the browser closed its command pipe");
    done += static_cast<size_t>(n);
  }
}

nlohmann::json HeadlessChromium::ReadMessage(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const size_t end = buffer_.find('\0');
    if (end != std::string::npos) {
      const std::string text = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      return nlohmann::json::parse(text);
    }
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) throw std::runtime_error("the browser did not answer in time");
    pollfd p{from_browser_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[65536];
    const ssize_t n = read(from_browser_, chunk, sizeof(chunk));
    if (n <= 0) throw std::runtime_error("the browser closed its answer pipe");
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

void HeadlessChromium::HandleEvent(const nlohmann::json& m) {
  const std::string method = m.value("method", std::string());
  const nlohmann::json& p = m.contains("params") ? m["params"] : nlohmann::json::object();
  if (method == "Page.loadEventFired") {
    loaded_ = true;
  } else if (method == "Runtime.consoleAPICalled") {
    const std::string type = p.value("type", std::string());
    const std::string text = ArgsText(p.value("args", nlohmann::json::array()));
    console_.push_back(type + ": " + text);
    if (type == "error" || type == "assert") errors_.push_back("console." + type + ": " + text);
  } else if (method == "Runtime.exceptionThrown") {
    const auto& d = p["exceptionDetails"];
    std::string text = d.value("text", std::string());
    if (d.contains("exception") && d["exception"].contains("description"))
      text += " " + d["exception"]["description"].get<std::string>();
    errors_.push_back("exception: " + text);
  } else if (method == "Log.entryAdded") {
    const auto& e = p["entry"];
    const std::string level = e.value("level", std::string());
    const std::string text = e.value("text", std::string()) + " " + e.value("url", std::string());
    console_.push_back("log " + level + ": " + text);
    if (level == "error") errors_.push_back("log: " + text);
  }
}

nlohmann::json HeadlessChromium::Call(const std::string& method, const nlohmann::json& params,
                                      bool on_page) {
  const int id = next_id_++;
  nlohmann::json message = {{"id", id}, {"method", method}, {"params", params}};
  if (on_page) message["sessionId"] = session_;
  Send(message);
  for (;;) {
    const nlohmann::json m = ReadMessage(milliseconds(60000));
    if (m.contains("id") && m["id"] == id) {
      if (m.contains("error")) throw std::runtime_error(method + ": " + m["error"].dump());
      return m.value("result", nlohmann::json::object());
    }
    HandleEvent(m);
  }
}

void HeadlessChromium::Navigate(const std::string& url) {
  loaded_ = false;
  const nlohmann::json r = Call("Page.navigate", {{"url", url}});
  if (r.contains("errorText")) throw std::runtime_error("navigate: " + r["errorText"].dump());
  const auto deadline = Clock::now() + milliseconds(60000);
  while (!loaded_) {
    const auto left = std::chrono::duration_cast<milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) throw std::runtime_error("no load event from " + url);
    HandleEvent(ReadMessage(left));
  }
}

nlohmann::json HeadlessChromium::Evaluate(const std::string& expression) {
  const nlohmann::json r =
      Call("Runtime.evaluate",
           {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
  if (r.contains("exceptionDetails")) {
    const auto& d = r["exceptionDetails"];
    std::string text = d.value("text", std::string());
    if (d.contains("exception") && d["exception"].contains("description"))
      text += " " + d["exception"]["description"].get<std::string>();
    throw std::runtime_error("evaluate '" + expression + "': " + text);
  }
  return r["result"].value("value", nlohmann::json());
}

bool HeadlessChromium::WaitFor(const std::string& expression, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (Evaluate("Boolean(" + expression + ")") == true) return true;
    std::this_thread::sleep_for(milliseconds(100));
  }
  return false;
}

std::string HeadlessChromium::ScreenshotPng() {
  const nlohmann::json r = Call("Page.captureScreenshot", {{"format", "png"}});
  return DecodeBase64(r["data"].get<std::string>());
}

std::string DecodeBase64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  int bits = 0;
  uint32_t acc = 0;  // the last 24 bits read (no more are ever needed)
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;  // '=' padding and line breaks
    acc = ((acc << 6) | static_cast<uint32_t>(v)) & 0xffffff;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

}  // namespace rsslam::testing
