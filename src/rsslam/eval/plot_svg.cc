#include "rsslam/eval/plot_svg.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

constexpr const char* kColours[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#17becf"};

struct Box {
  double x0, y0, w, h;  // pixels
};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double Span() const { return hi > lo ? hi - lo : 1.0; }
};

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') {
      o += "&lt;";
    } else if (c == '>') {
      o += "&gt;";
    } else if (c == '&') {
      o += "&amp;";
    } else {
      o += c;
    }
  }
  return o;
}

std::string BaseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}

void Polyline(std::ostream& out, const std::vector<std::pair<double, double>>& pts,
              const char* colour, double width) {
  out << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width
      << "\" points=\"";
  std::ostringstream coords;  // own stream: fixed 2-digit format must not leak into `out`
  coords << std::fixed << std::setprecision(2);
  for (const auto& [x, y] : pts) coords << x << ',' << y << ' ';
  out << coords.str() << "\"/>\n";
}

void Frame(std::ostream& out, const Box& b, const std::string& title, const std::string& xlabel,
           const std::string& ylabel, const Range& xr, const Range& yr) {
  out << "<rect x=\"" << b.x0 << "\" y=\"" << b.y0 << "\" width=\"" << b.w << "\" height=\"" << b.h
      << "\" fill=\"white\" stroke=\"#888\"/>\n";
  out << "<text x=\"" << b.x0 + b.w / 2 << "\" y=\"" << b.y0 - 8
      << "\" text-anchor=\"middle\" font-size=\"15\">" << Escape(title) << "</text>\n";
  out << "<text x=\"" << b.x0 + b.w / 2 << "\" y=\"" << b.y0 + b.h + 34
      << "\" text-anchor=\"middle\" font-size=\"12\">" << Escape(xlabel) << "</text>\n";
  out << "<text transform=\"translate(" << b.x0 - 42 << ',' << b.y0 + b.h / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" << Escape(ylabel)
      << "</text>\n";
  // Range labels at the corners: enough to read magnitudes without a tick algorithm.
  out << "<text x=\"" << b.x0 << "\" y=\"" << b.y0 + b.h + 16 << "\" font-size=\"11\">"
      << Num(xr.lo) << "</text>\n";
  out << "<text x=\"" << b.x0 + b.w << "\" y=\"" << b.y0 + b.h + 16
      << "\" text-anchor=\"end\" font-size=\"11\">" << Num(xr.hi) << "</text>\n";
  out << "<text x=\"" << b.x0 - 4 << "\" y=\"" << b.y0 + b.h
      << "\" text-anchor=\"end\" font-size=\"11\">" << Num(yr.lo) << "</text>\n";
  out << "<text x=\"" << b.x0 - 4 << "\" y=\"" << b.y0 + 10
      << "\" text-anchor=\"end\" font-size=\"11\">" << Num(yr.hi) << "</text>\n";
}

// The top view's axes: the two along which the reference extends most.
void TopViewAxes(const std::vector<EvalResult>& results, int* a0, int* a1) {
  Range axis[3];
  for (const EvalResult& r : results) {
    for (const Vec3& p : r.ref_position) {
      for (int c = 0; c < 3; ++c) axis[c].Add(p[c]);
    }
  }
  int drop = 2;
  for (int c = 0; c < 3; ++c) {
    if (axis[c].Span() < axis[drop].Span()) drop = c;
  }
  *a0 = drop == 0 ? 1 : 0;
  *a1 = drop == 2 ? 1 : 2;
}

// Where the two panels put a point: the top view (same metres per pixel on both axes) and the
// error over the key from the first one.
struct PlotMapping {
  Box top{70, 50, 440, 440}, err{620, 50, 440, 440};
  int a0 = 0, a1 = 1;
  Range xr, yr, kr, er;
  double key0 = 0, scale = 1, cx = 0, cy = 0;

  explicit PlotMapping(const std::vector<EvalResult>& results) {
    TopViewAxes(results, &a0, &a1);
    for (const EvalResult& r : results) {
      for (size_t k = 0; k < r.key.size(); ++k) {
        for (const Vec3* p : {&r.ref_position[k], &r.est_position[k]}) {
          xr.Add((*p)[a0]);
          yr.Add((*p)[a1]);
        }
        kr.Add(r.key[k]);
        er.Add(r.error_m[k]);
      }
    }
    er.lo = 0.0;
    if (!(er.hi > 0.0)) er.hi = 1.0;
    key0 = kr.lo;
    kr.hi -= key0;
    kr.lo = 0.0;
    scale = std::min(top.w / xr.Span(), top.h / yr.Span());
    cx = 0.5 * (xr.lo + xr.hi);
    cy = 0.5 * (yr.lo + yr.hi);
  }
  std::pair<double, double> ToTop(const Vec3& p) const {
    return std::make_pair(top.x0 + top.w / 2 + (p[a0] - cx) * scale,
                          top.y0 + top.h / 2 - (p[a1] - cy) * scale);
  }
  std::pair<double, double> ToErr(double key, double e) const {
    return std::make_pair(err.x0 + (key - key0) / kr.Span() * err.w,
                          err.y0 + err.h - e / er.Span() * err.h);
  }
  // The world span the top view shows.
  void TopView(Range* view_x, Range* view_y) const {
    view_x->lo = cx - top.w / 2 / scale;
    view_x->hi = cx + top.w / 2 / scale;
    view_y->lo = cy - top.h / 2 / scale;
    view_y->hi = cy + top.h / 2 / scale;
  }
};

// Estimate i: its path in the top view, its error curve and its legend line with its ATE.
void DrawEstimate(std::ostream& out, const PlotMapping& m, const EvalResult& r, size_t i) {
  const char* colour = kColours[i % (sizeof(kColours) / sizeof(kColours[0]))];
  std::vector<std::pair<double, double>> pts;
  for (const Vec3& p : r.est_position) pts.push_back(m.ToTop(p));
  Polyline(out, pts, colour, 1.2);
  pts.clear();
  for (size_t k = 0; k < r.key.size(); ++k) pts.push_back(m.ToErr(r.key[k], r.error_m[k]));
  Polyline(out, pts, colour, 1.2);
  const double ly = 573 + 18 * static_cast<double>(i);
  out << "<line x1=\"70\" y1=\"" << ly << "\" x2=\"100\" y2=\"" << ly << "\" stroke=\"" << colour
      << "\" stroke-width=\"3\"/>\n<text x=\"106\" y=\"" << ly + 4 << "\" font-size=\"12\">"
      << Escape(BaseName(r.est_name)) << " — ATE rmse " << Num(r.ate_m.rmse) << " m, align "
      << AlignmentName(r.alignment) << ", scale " << Num(r.S_ref_est.scale()) << "</text>\n";
}

}  // namespace

void WriteComparisonSvg(const std::string& path, const std::vector<EvalResult>& results,
                        const std::string& key_label) {
  RSSLAM_CHECK(!results.empty());
  const PlotMapping m(results);
  const double W = 1100, H = 578 + 18.0 * static_cast<double>(results.size());
  Range view_x, view_y;
  m.TopView(&view_x, &view_y);

  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" viewBox=\"0 0 " << W << ' ' << H << "\" font-family=\"sans-serif\">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"#f8f8f8\"/>\n";
  const char* names = "xyz";
  Frame(out, m.top, "trajectories from above (aligned)", std::string(1, names[m.a0]) + " [m]",
        std::string(1, names[m.a1]) + " [m]", view_x, view_y);
  Frame(out, m.err, "translation error", key_label + " from start", "error [m]", m.kr, m.er);

  std::vector<std::pair<double, double>> pts;
  for (const Vec3& p : results.front().ref_position) pts.push_back(m.ToTop(p));
  Polyline(out, pts, "black", 2.0);
  for (size_t i = 0; i < results.size(); ++i) DrawEstimate(out, m, results[i], i);
  out << "<line x1=\"70\" y1=\"555\" x2=\"100\" y2=\"555\" stroke=\"black\" stroke-width=\"3\"/>\n"
      << "<text x=\"106\" y=\"559\" font-size=\"12\">reference "
      << Escape(BaseName(results.front().ref_name)) << "</text>\n";
  out << "</svg>\n";

  std::ofstream f(path);
  if (!f) throw InputError(path, 0, "cannot open file for writing");
  f << out.str();
  if (!f) throw InputError(path, 0, "write failed");
}

}  // namespace rsslam::eval
