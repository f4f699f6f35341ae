#pragma once
// PLY (Stanford polygon format), ascii and binary little/big endian, any
// properties. The "vertex" element is the point cloud; other elements (faces...)
// are parsed past and ignored.
//
// Mapping into PointCloud: x y z -> xyz; intensity -> intensity; t (integer,
// nanoseconds since the scan start, as ouster_ros writes it) / time (seconds
// relative to stamp) / timestamp (absolute seconds; stamp = smallest) -> time;
// ring -> ring; label -> label; every other scalar property (e.g. RELLIS-3D's
// reflectivity, noise, range) -> extras of the same name. List properties on
// vertices are skipped. A "comment sylva_stamp S" header line sets stamp.
#include <string>
#include <string_view>

#include "sylva/io/cloud_file.hpp"

namespace sylva::io {

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

CloudFile read_ply(const std::string& path);
CloudFile read_ply_memory(std::string_view data, const std::string& source);

// Writes xyz (float, or double when |coordinate| > 1e5 to keep millimetres),
// intensity (float), time (double, seconds relative to stamp), ring and label
// (ushort) and extras (double), atomically.
// PlyTime::Nanoseconds writes time as `uint t` (ns since stamp, ouster_ros style) instead.
enum class PlyTime { Seconds, Nanoseconds };
void write_ply(const std::string& path, const PointCloud& cloud, PlyFormat format = PlyFormat::BinaryLittleEndian,
               PlyTime time = PlyTime::Seconds);
std::string encode_ply(const PointCloud& cloud, PlyFormat format, PlyTime time = PlyTime::Seconds);

}  // namespace sylva::io
