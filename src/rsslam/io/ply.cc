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

// What the header declares about the vertex element (PlyCloud keeps the rest).
struct PlyHeader {
  std::vector<Property> props;
  int64_t vertex_count = 0;
};

// A header's parsing state: which lines have been seen so far.
struct HeaderState {
  bool have_format = false, in_vertex = false, vertex_seen = false;
};

void ParseFormatLine(const std::vector<std::string>& f, const std::string& file, int line_no,
                     PlyCloud* cloud) {
  if (f.size() != 3 || f[2] != "1.0") {
    throw InputError(file, line_no,
                     "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
  }
  if (f[1] == "ascii") {
    cloud->format = PlyFormat::kAscii;
  } else if (f[1] == "binary_little_endian") {
    cloud->format = PlyFormat::kBinaryLittleEndian;
  } else if (f[1] == "binary_big_endian") {
    cloud->format = PlyFormat::kBinaryBigEndian;
  } else {
    throw InputError(file, line_no, "unknown PLY format '" + f[1] + "'");
  }
}

void ParseElementLine(const std::vector<std::string>& f, const std::string& file, int line_no,
                      HeaderState* state, PlyHeader* header) {
  if (f.size() != 3) throw InputError(file, line_no, "expected 'element <name> <count>'");
  const long long count = ParseInteger(f[2], file, line_no, "the element count");
  if (count < 0) throw InputError(file, line_no, "expected a non-negative element count");
  state->in_vertex = f[1] == "vertex";
  if (state->in_vertex) {
    if (state->vertex_seen) throw InputError(file, line_no, "a second vertex element");
    state->vertex_seen = true;
    header->vertex_count = count;
  } else if (!state->vertex_seen) {
    // Elements before the vertex one would have to be skipped in binary files.
    throw InputError(file, line_no, "expected the vertex element first, found '" + f[1] + "'");
  }
}

void ParsePropertyLine(const std::vector<std::string>& f, const std::string& file, int line_no,
                       const HeaderState& state, PlyHeader* header, PlyCloud* cloud) {
  if (!state.in_vertex) return;  // properties of later elements are never read
  if (f.size() >= 2 && f[1] == "list") {
    throw InputError(file, line_no, "list properties in the vertex element are not supported");
  }
  Property p;
  if (f.size() != 3 || !LookUpType(f[1], &p.type)) {
    throw InputError(file, line_no, "expected 'property <scalar type> <name>'");
  }
  p.name = f[2];
  header->props.push_back(p);
  cloud->vertex_properties.push_back(p.name);
}

// Reads the header up to end_header (the line count in *line_no), filling the cloud's format,
// header lines and property names.
PlyHeader ParseHeader(std::istream& in, const std::string& file, int* line_no, PlyCloud* cloud) {
  PlyHeader header;
  HeaderState state;
  bool ended = false;
  std::string raw;
  while (std::getline(in, raw)) {
    ++*line_no;
    const std::string line = Trim(raw);
    cloud->header_lines.push_back(line);
    if (*line_no == 1) {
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
      ParseFormatLine(f, file, *line_no, cloud);
      state.have_format = true;
    } else if (f[0] == "element") {
      ParseElementLine(f, file, *line_no, &state, &header);
    } else if (f[0] == "property") {
      ParsePropertyLine(f, file, *line_no, state, &header, cloud);
    } else {
      throw InputError(file, *line_no, "unexpected header line '" + line + "'");
    }
  }
  if (!ended) throw InputError(file, *line_no, "expected 'end_header', the file ended first");
  if (!state.have_format)
    throw InputError(file, *line_no, "expected a 'format' line in the header");
  if (!state.vertex_seen) throw InputError(file, *line_no, "expected a vertex element");
  return header;
}

// The vertex properties a point is made of, by position (-1: absent).
struct Columns {
  int x = -1, y = -1, z = -1, intensity = -1, red = -1, green = -1, blue = -1, keyframe = -1;
};

Columns FindColumns(const std::vector<Property>& props, const std::string& file, int line_no) {
  Columns c;
  for (int k = 0; k < static_cast<int>(props.size()); ++k) {
    const std::string& n = props[k].name;
    if (n == "x") c.x = k;
    if (n == "y") c.y = k;
    if (n == "z") c.z = k;
    if (n == "intensity") c.intensity = k;
    if (n == "red") c.red = k;
    if (n == "green") c.green = k;
    if (n == "blue") c.blue = k;
    if (n == "keyframe" && !props[k].type.is_float) c.keyframe = k;
  }
  if (c.x < 0 || c.y < 0 || c.z < 0) {
    throw InputError(file, line_no, "expected vertex properties x, y and z");
  }
  return c;
}

// Vertex v's values in property order; returns its line (0 in binary files).
int ReadVertexValues(std::istream& in, const std::string& file, const PlyHeader& header,
                     PlyFormat format, int64_t v, int* line_no, std::vector<double>* values) {
  const std::vector<Property>& props = header.props;
  if (format == PlyFormat::kAscii) {
    std::string raw;
    if (!std::getline(in, raw)) {
      throw InputError(file, *line_no,
                       "expected " + std::to_string(header.vertex_count) +
                           " vertices, the file ended after " + std::to_string(v));
    }
    const int line = ++*line_no;
    const std::vector<std::string> f = SplitFields(raw);
    if (f.size() != props.size()) {
      throw InputError(file, line,
                       "expected " + std::to_string(props.size()) + " values per vertex, found " +
                           std::to_string(f.size()));
    }
    for (size_t k = 0; k < props.size(); ++k) {
      (*values)[k] = ParseFiniteDouble(f[k], file, line, props[k].name);
    }
    return line;
  }
  unsigned char bytes[8];
  for (size_t k = 0; k < props.size(); ++k) {
    in.read(reinterpret_cast<char*>(bytes), props[k].type.size);
    if (in.gcount() != props[k].type.size) {
      throw InputError(file, 0,
                       "truncated binary data: expected " + std::to_string(header.vertex_count) +
                           " vertices, found " + std::to_string(v) + " complete ones");
    }
    (*values)[k] = DecodeBinary(bytes, props[k].type, format == PlyFormat::kBinaryBigEndian);
  }
  return 0;
}

PlyPoint PointFromValues(const std::vector<double>& values, const Columns& c,
                         const std::string& file, int line) {
  PlyPoint p;
  p.x = ToFloat(values[c.x], file, line, "x");
  p.y = ToFloat(values[c.y], file, line, "y");
  p.z = ToFloat(values[c.z], file, line, "z");
  if (c.intensity >= 0) {
    p.intensity = ToFloat(values[c.intensity], file, line, "intensity");
  } else if (c.red >= 0 && c.green >= 0 && c.blue >= 0) {
    p.intensity = ToFloat(0.299 * values[c.red] + 0.587 * values[c.green] + 0.114 * values[c.blue],
                          file, line, "red/green/blue");
  }
  if (c.keyframe >= 0) p.keyframe = KeyframeIndex(values[c.keyframe], file, line);
  return p;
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
  const PlyHeader header = ParseHeader(in, file, &line_no, &cloud);
  const Columns columns = FindColumns(header.props, file, line_no);
  std::vector<double> values(header.props.size());
  for (int64_t v = 0; v < header.vertex_count; ++v) {
    const int line = ReadVertexValues(in, file, header, cloud.format, v, &line_no, &values);
    cloud.points.push_back(PointFromValues(values, columns, file, line));
  }
  return cloud;
}

}  // namespace rsslam
