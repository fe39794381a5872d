#include "rsslam/io/ply.h"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <locale>
#include <sstream>

#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam {
namespace {

bool Finite(const PlyPoint& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         std::isfinite(p.intensity);
}

uint8_t GreyByte(float intensity) {
  const float v = std::round(intensity);
  return static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

void PutUint32LittleEndian(std::ostream& out, uint32_t bits) {
  const char bytes[4] = {static_cast<char>(bits & 0xff), static_cast<char>((bits >> 8) & 0xff),
                         static_cast<char>((bits >> 16) & 0xff),
                         static_cast<char>((bits >> 24) & 0xff)};
  out.write(bytes, 4);
}

void PutFloatLittleEndian(std::ostream& out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  PutUint32LittleEndian(out, bits);
}

// ---- reading ----

struct PropertyType {
  int size = 0;
  bool is_float = false;
  bool is_signed = false;
};

bool LookUpType(const std::string& name, PropertyType* t) {
  struct Entry {
    const char* name;
    PropertyType type;
  };
  static const Entry kTypes[] = {
      {"char", {1, false, true}},    {"int8", {1, false, true}},    {"uchar", {1, false, false}},
      {"uint8", {1, false, false}},  {"short", {2, false, true}},   {"int16", {2, false, true}},
      {"ushort", {2, false, false}}, {"uint16", {2, false, false}}, {"int", {4, false, true}},
      {"int32", {4, false, true}},   {"uint", {4, false, false}},   {"uint32", {4, false, false}},
      {"float", {4, true, true}},    {"float32", {4, true, true}},  {"double", {8, true, true}},
      {"float64", {8, true, true}}};
  for (const Entry& e : kTypes) {
    if (name == e.name) {
      *t = e.type;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  PropertyType type;
};

// Decodes one binary scalar (bytes in file order) to double.
double DecodeBinary(const unsigned char* bytes, const PropertyType& t, bool big_endian) {
  uint64_t u = 0;
  for (int i = 0; i < t.size; ++i) {
    const int shift = 8 * (big_endian ? (t.size - 1 - i) : i);
    u |= static_cast<uint64_t>(bytes[i]) << shift;
  }
  if (t.is_float) {
    if (t.size == 4) {
      const uint32_t b = static_cast<uint32_t>(u);
      float f;
      std::memcpy(&f, &b, 4);
      return f;
    }
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  if (!t.is_signed) return static_cast<double>(u);
  // Sign-extend from t.size bytes.
  const int bits = 8 * t.size;
  const uint64_t sign = uint64_t{1} << (bits - 1);
  const int64_t s = static_cast<int64_t>((u ^ sign)) - static_cast<int64_t>(sign);
  return static_cast<double>(s);
}

// double -> float is undefined outside float's range: a file with such a value is rejected.
// The limit is FLT_MAX plus half its ulp (2^103), not FLT_MAX: decimal text of FLT_MAX with
// float's 9 significant digits (3.40282347e+38, what the ASCII writer prints) lies just above
// FLT_MAX yet rounds to it, and must read back.
float ToFloat(double v, const std::string& file, int line, const std::string& name) {
  static const double kLimit = static_cast<double>(FLT_MAX) + std::ldexp(1.0, 103);
  if (std::isfinite(v) && std::fabs(v) >= kLimit) {
    throw InputError(file, line, "value of '" + name + "' is out of float range");
  }
  return static_cast<float>(v);
}

// The `keyframe` property: -1 or a pose index; anything else (or out of int32) is rejected rather
// than cast (out-of-range double -> int is undefined).
int32_t KeyframeIndex(double v, const std::string& file, int line) {
  if (!(v >= -1.0 && v <= 2147483647.0) || v != std::floor(v)) {
    std::ostringstream s;
    s << "expected 'keyframe' to be -1 or a keyframe index, found " << v;
    throw InputError(file, line, s.str());
  }
  return static_cast<int32_t>(v);
}

}  // namespace

int64_t WritePly(std::ostream& out, const std::vector<PlyPoint>& points, PlyFormat format) {
  RSSLAM_CHECK(format != PlyFormat::kBinaryBigEndian);
  int64_t n = 0;
  for (const PlyPoint& p : points) n += Finite(p) ? 1 : 0;
  out.imbue(std::locale::classic());
  out << "ply\n"
      << (format == PlyFormat::kAscii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n")
      << "comment rsslam semi-dense point cloud\n"
      << "element vertex " << n << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property float intensity\nproperty int keyframe\n"
      << "end_header\n";
  if (format == PlyFormat::kAscii)
    out << std::setprecision(std::numeric_limits<float>::max_digits10);
  for (const PlyPoint& p : points) {
    if (!Finite(p)) continue;
    const uint8_t g = GreyByte(p.intensity);
    if (format == PlyFormat::kAscii) {
      const int gi = g;
      out << p.x << ' ' << p.y << ' ' << p.z << ' ' << gi << ' ' << gi << ' ' << gi << ' '
          << p.intensity << ' ' << p.keyframe << '\n';
    } else {
      PutFloatLittleEndian(out, p.x);
      PutFloatLittleEndian(out, p.y);
      PutFloatLittleEndian(out, p.z);
      const char rgb[3] = {static_cast<char>(g), static_cast<char>(g), static_cast<char>(g)};
      out.write(rgb, 3);
      PutFloatLittleEndian(out, p.intensity);
      PutUint32LittleEndian(out, static_cast<uint32_t>(p.keyframe));
    }
  }
  return n;
}

int64_t WritePly(const std::string& path, const std::vector<PlyPoint>& points, PlyFormat format) {
  const std::string tmp = path + ".partial";
  int64_t n = 0;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, 0, "cannot open for writing (is the folder writable?)");
    n = WritePly(out, points, format);
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw InputError(path, 0, "write error (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path, 0, "cannot move the finished file into place: " + ec.message());
  }
  return n;
}

PlyCloud ReadPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open file for reading");
  return ParsePly(in, path);
}

PlyCloud ParsePly(std::istream& in, const std::string& file) {
  PlyCloud cloud;
  int line_no = 0;
  std::string raw;
  bool have_format = false, in_vertex = false, vertex_seen = false, ended = false;
  int64_t vertex_count = 0;
  std::vector<Property> props;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = Trim(raw);
    cloud.header_lines.push_back(line);
    if (line_no == 1) {
      if (line != "ply") throw InputError(file, 1, "expected 'ply' as the first line");
      continue;
    }
    const std::vector<std::string> f = SplitFields(line);
    if (f.empty()) continue;
    if (f[0] == "end_header") {
      ended = true;
      break;
    }
    if (f[0] == "comment" || f[0] == "obj_info") continue;
    if (f[0] == "format") {
      if (f.size() != 3 || f[2] != "1.0") {
        throw InputError(file, line_no,
                         "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      }
      if (f[1] == "ascii") {
        cloud.format = PlyFormat::kAscii;
      } else if (f[1] == "binary_little_endian") {
        cloud.format = PlyFormat::kBinaryLittleEndian;
      } else if (f[1] == "binary_big_endian") {
        cloud.format = PlyFormat::kBinaryBigEndian;
      } else {
        throw InputError(file, line_no, "unknown PLY format '" + f[1] + "'");
      }
      have_format = true;
    } else if (f[0] == "element") {
      if (f.size() != 3) throw InputError(file, line_no, "expected 'element <name> <count>'");
      const long long count = ParseInteger(f[2], file, line_no, "the element count");
      if (count < 0) throw InputError(file, line_no, "expected a non-negative element count");
      in_vertex = f[1] == "vertex";
      if (in_vertex) {
        if (vertex_seen) throw InputError(file, line_no, "a second vertex element");
        vertex_seen = true;
        vertex_count = count;
      } else if (!vertex_seen) {
        // Elements before the vertex one would have to be skipped in binary files.
        throw InputError(file, line_no, "expected the vertex element first, found '" + f[1] + "'");
      }
    } else if (f[0] == "property") {
      if (!in_vertex) continue;  // properties of later elements are never read
      if (f.size() >= 2 && f[1] == "list") {
        throw InputError(file, line_no, "list properties in the vertex element are not supported");
      }
      Property p;
      if (f.size() != 3 || !LookUpType(f[1], &p.type)) {
        throw InputError(file, line_no, "expected 'property <scalar type> <name>'");
      }
      p.name = f[2];
      props.push_back(p);
      cloud.vertex_properties.push_back(p.name);
    } else {
      throw InputError(file, line_no, "unexpected header line '" + line + "'");
    }
  }
  if (!ended) throw InputError(file, line_no, "expected 'end_header', the file ended first");
  if (!have_format) throw InputError(file, line_no, "expected a 'format' line in the header");
  if (!vertex_seen) throw InputError(file, line_no, "expected a vertex element");
  int ix = -1, iy = -1, iz = -1, ii = -1, ir = -1, ig = -1, ib = -1, ik = -1;
  for (int k = 0; k < static_cast<int>(props.size()); ++k) {
    const std::string& n = props[k].name;
    if (n == "x") ix = k;
    if (n == "y") iy = k;
    if (n == "z") iz = k;
    if (n == "intensity") ii = k;
    if (n == "red") ir = k;
    if (n == "green") ig = k;
    if (n == "blue") ib = k;
    if (n == "keyframe" && !props[k].type.is_float) ik = k;
  }
  if (ix < 0 || iy < 0 || iz < 0) {
    throw InputError(file, line_no, "expected vertex properties x, y and z");
  }

  std::vector<double> values(props.size());
  std::vector<unsigned char> bytes(8);
  for (int64_t v = 0; v < vertex_count; ++v) {
    int line = 0;
    if (cloud.format == PlyFormat::kAscii) {
      if (!std::getline(in, raw)) {
        throw InputError(file, line_no,
                         "expected " + std::to_string(vertex_count) +
                             " vertices, the file ended after " + std::to_string(v));
      }
      line = ++line_no;
      const std::vector<std::string> f = SplitFields(raw);
      if (f.size() != props.size()) {
        throw InputError(file, line,
                         "expected " + std::to_string(props.size()) + " values per vertex, found " +
                             std::to_string(f.size()));
      }
      for (size_t k = 0; k < props.size(); ++k) {
        values[k] = ParseFiniteDouble(f[k], file, line, props[k].name);
      }
    } else {
      for (size_t k = 0; k < props.size(); ++k) {
        in.read(reinterpret_cast<char*>(bytes.data()), props[k].type.size);
        if (in.gcount() != props[k].type.size) {
          throw InputError(file, 0,
                           "truncated binary data: expected " + std::to_string(vertex_count) +
                               " vertices, found " + std::to_string(v) + " complete ones");
        }
        values[k] =
            DecodeBinary(bytes.data(), props[k].type, cloud.format == PlyFormat::kBinaryBigEndian);
      }
    }
    PlyPoint p;
    p.x = ToFloat(values[ix], file, line, "x");
    p.y = ToFloat(values[iy], file, line, "y");
    p.z = ToFloat(values[iz], file, line, "z");
    if (ii >= 0) {
      p.intensity = ToFloat(values[ii], file, line, "intensity");
    } else if (ir >= 0 && ig >= 0 && ib >= 0) {
      p.intensity = ToFloat(0.299 * values[ir] + 0.587 * values[ig] + 0.114 * values[ib], file,
                            line, "red/green/blue");
    }
    if (ik >= 0) p.keyframe = KeyframeIndex(values[ik], file, line);
    cloud.points.push_back(p);
  }
  return cloud;
}

}  // namespace rsslam
