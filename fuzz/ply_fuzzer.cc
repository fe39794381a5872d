// Fuzzes ParsePly: any input must parse or raise InputError; what parses must survive a
// write / re-read round trip with the same number of points.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "rsslam/io/ply.h"
#include "rsslam/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  rsslam::PlyCloud cloud;
  try {
    cloud = rsslam::ParsePly(in, "fuzz.ply");
  } catch (const rsslam::InputError&) {
    return 0;
  }
  size_t finite = 0;
  for (const rsslam::PlyPoint& p : cloud.points) {
    finite += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
              std::isfinite(p.intensity);
  }
  for (rsslam::PlyFormat format :
       {rsslam::PlyFormat::kBinaryLittleEndian, rsslam::PlyFormat::kAscii}) {
    std::stringstream out;
    rsslam::WritePly(out, cloud.points, format);
    const rsslam::PlyCloud again = rsslam::ParsePly(out, "round-trip.ply");
    if (again.points.size() != finite) std::abort();
  }
  return 0;
}
