// PLY point clouds: the `pointcloud.ply` output of `rsslam run`, and a reader for checking it.
//
// The writer emits one `vertex` element with
//   float x, float y, float z, uchar red, uchar green, uchar blue, float intensity, int keyframe
// which Open3D and MeshLab read as coloured points (they ignore the scalars), PCL reads into
// PointXYZI / PointXYZRGB, and CloudCompare reads as colours plus "intensity" and "keyframe"
// scalar fields. red = green = blue = the grey value rounded and clamped to [0, 255];
// `intensity` keeps the unclamped float; `keyframe` is the pose (0-based line) in the run's
// keyframes.txt of the keyframe whose depth map holds the point, -1 when unknown. Binary files
// are little-endian whatever the host is.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace rsslam {

struct PlyPoint {
  float x = 0, y = 0, z = 0;  // world frame, metres (or the map's scale)
  float intensity = 0;        // grey value, nominally [0, 255]
  int32_t keyframe = -1;      // host keyframe (see above), -1 when unknown
};

enum class PlyFormat { kBinaryLittleEndian, kAscii, kBinaryBigEndian /* read only */ };

// Writes the points; a point with a non-finite coordinate or intensity is left out (a depth
// estimate gone bad must not reach the file as "nan"). Returns the number of points written.
// The file appears complete or not at all (written beside it, then renamed). InputError if the
// file cannot be written.
int64_t WritePly(const std::string& path, const std::vector<PlyPoint>& points,
                 PlyFormat format = PlyFormat::kBinaryLittleEndian);
int64_t WritePly(std::ostream& out, const std::vector<PlyPoint>& points, PlyFormat format);

struct PlyCloud {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<std::string> header_lines;       // as in the file, without the line ends
  std::vector<std::string> vertex_properties;  // names, in file order
  // intensity from `intensity`, else from red/green/blue, else 0; keyframe from `keyframe`, else -1
  std::vector<PlyPoint> points;
};

// Reads the `vertex` element (which must be the first element; later elements are ignored) of
// an ASCII or binary PLY with scalar vertex properties. InputError "file:line: ..." on a bad
// header, a missing x/y/z, list properties in the vertex element, or truncated / bad data.
PlyCloud ReadPly(const std::string& path);
PlyCloud ParsePly(std::istream& in, const std::string& file);

}  // namespace rsslam
