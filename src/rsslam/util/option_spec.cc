#include "rsslam/util/option_spec.h"

#include <sstream>

namespace rsslam {
namespace {

std::string Number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

std::string OptionSpec::RangeText() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi) {
    return std::string("in ") + (min_open ? "(" : "[") + Number(min) + ", " + Number(max) +
           (max_open ? ")" : "]");
  }
  if (lo) return std::string(min_open ? "> " : ">= ") + Number(min);
  if (hi) return std::string(max_open ? "< " : "<= ") + Number(max);
  return "that is finite";
}

void OptionRangeChecker::Check(double v, const OptionSpec& spec) const {
  if (std::isfinite(v) && spec.Contains(v)) return;
  throw InputError("", 0,
                   "option " + prefix_ + spec.key + ": expected a value " + spec.RangeText() +
                       ", found " + Number(v));
}

}  // namespace rsslam
