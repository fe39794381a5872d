#include "demo_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "rsslam/system/options.h"
#include "rsslam/util/error.h"

namespace rsslam::app {
namespace {

bool SystemKnowsMode(const std::string& mode) {
  try {
    system::ParseRollingShutterMode(mode);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::string Format(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, *v);
  return buf;
}

struct Cells {
  std::vector<std::string> values;
};

const std::vector<std::string>& Header() {
  static const std::vector<std::string> h = {
      "setup",       "ATE rmse [m]", "Hedborg [m2]",          "eps/L [m]",
      "lost/frames", "frames/s",     "mu_runs +- sigma_runs", "successes/runs"};
  return h;
}

std::vector<std::string> RowCells(const DemoRow& r) {
  const auto& s = r.stability;
  std::string stability = s.mean_runs
                              ? Format(s.mean_runs, "%.2f") + " +- " + Format(s.std_runs, "%.2f")
                              : std::string("- (no success)");
  if (!r.complete) stability += " (interrupted)";
  char fps[32];
  std::snprintf(fps, sizeof(fps), "%.1f", r.frames_per_s);
  return {r.setup,
          Format(r.ate_rmse_m, "%.4f"),
          Format(r.hedborg_m2, "%.5f"),
          Format(r.hedborg_per_m, "%.5f"),
          std::to_string(r.lost) + "/" + std::to_string(r.frames),
          fps,
          stability,
          std::to_string(s.successes) + "/" + std::to_string(s.runs)};
}

nlohmann::json Optional(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

const std::vector<DemoSetup>& AllDemoSetups() {
  // Thesis chapter 4: [GT] global shutter, [LSD-SLAM] rolling shutter untreated, [LSD-SLAM-RS]
  // rectified (both models of §3.1), and beyond the thesis the rolling-shutter-aware residual.
  static const std::vector<DemoSetup> setups = {
      {"GS/off", "gs", "off"},
      {"RS/off", "rs", "off"},
      {"RS/rectify-rotation", "rs", "rectify-rotation"},
      {"RS/rectify", "rs", "rectify"},
      {"RS/aware", "rs", "aware"},
  };
  return setups;
}

std::vector<DemoSetup> DemoSetups(bool with_gs, std::vector<std::string>* skipped) {
  std::vector<DemoSetup> out;
  for (const DemoSetup& s : AllDemoSetups()) {
    if (!with_gs && s.sequence == "gs") continue;
    if (!SystemKnowsMode(s.rolling_shutter)) {
      if (skipped) skipped->push_back(s.name);
      continue;
    }
    out.push_back(s);
  }
  return out;
}

std::string SetupSlug(const std::string& name) {
  std::string slug;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)))
      slug += static_cast<char>(std::tolower(c));
    else if (!slug.empty() && slug.back() != '-')
      slug += '-';
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  return slug;
}

std::vector<std::string> DemoTableHeader() { return Header(); }

std::vector<std::vector<std::string>> DemoTableCells(const std::vector<DemoRow>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const DemoRow& r : rows) cells.push_back(RowCells(r));
  return cells;
}

std::string DemoTableText(const std::vector<DemoRow>& rows) {
  std::vector<std::vector<std::string>> table = {Header()};
  for (const DemoRow& r : rows) table.push_back(RowCells(r));
  std::vector<size_t> width(Header().size(), 0);
  for (const auto& row : table) {
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::ostringstream out;
  for (const auto& row : table) {
    for (size_t c = 0; c < row.size(); ++c) {
      if (c == 0) {
        out << row[c] << std::string(width[c] - row[c].size(), ' ');
      } else {
        out << "  " << std::string(width[c] - row[c].size(), ' ') << row[c];
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string DemoTableMarkdown(const std::vector<DemoRow>& rows) {
  std::ostringstream out;
  out << "|";
  for (const std::string& h : Header()) out << " " << h << " |";
  out << "\n|";
  for (size_t c = 0; c < Header().size(); ++c) out << (c == 0 ? "---|" : "---:|");
  out << "\n";
  for (const DemoRow& r : rows) {
    out << "|";
    for (const std::string& cell : RowCells(r)) out << " " << cell << " |";
    out << "\n";
  }
  return out.str();
}

nlohmann::json DemoTableJson(const std::vector<DemoRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const DemoRow& r : rows) {
    const auto& s = r.stability;
    j.push_back({{"setup", r.setup},
                 {"ate_rmse_m", Optional(r.ate_rmse_m)},
                 {"hedborg_m2", Optional(r.hedborg_m2)},
                 {"hedborg_per_m", Optional(r.hedborg_per_m)},
                 {"frames", r.frames},
                 {"lost", r.lost},
                 {"frames_per_s", r.frames_per_s},
                 {"stability",
                  {{"successes_wanted", r.successes_wanted},
                   {"max_runs", r.max_runs},
                   {"complete", r.complete},
                   {"successes", s.successes},
                   {"runs", s.runs},
                   {"runs_per_success", s.runs_per_success},
                   {"mean_runs", Optional(s.mean_runs)},
                   {"std_runs", Optional(s.std_runs)}}}});
  }
  return j;
}

ImageF SideBySide(const std::vector<const ImageF*>& images, int gap_px) {
  RSSLAM_CHECK(!images.empty());
  int width = gap_px * (static_cast<int>(images.size()) - 1), height = 0;
  for (const ImageF* im : images) {
    width += im->width();
    height = std::max(height, im->height());
  }
  ImageF out(width, height, 255.0f);
  int x0 = 0;
  for (const ImageF* im : images) {
    for (int y = 0; y < im->height(); ++y) {
      for (int x = 0; x < im->width(); ++x) out(x0 + x, y) = (*im)(x, y);
    }
    x0 += im->width() + gap_px;
  }
  return out;
}

double MeanAbsDifference(const ImageF& a, const ImageF& b, const std::vector<uint8_t>& mask) {
  RSSLAM_CHECK(a.SameSize(b));
  RSSLAM_CHECK(mask.empty() || mask.size() == static_cast<size_t>(a.width()) * a.height());
  double sum = 0.0;
  size_t n = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      if (!mask.empty() && !mask[static_cast<size_t>(y) * a.width() + x]) continue;
      sum += std::abs(a(x, y) - b(x, y));
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

}  // namespace rsslam::app
