#pragma once
// PCL's PCD v0.7 (and 0.6 headers without VIEWPOINT): DATA ascii, binary and
// binary_compressed (LZF) read; ascii and binary written.
//
// Mapping into PointCloud: x y z -> xyz; "intensity" -> intensity; "t" (uint32 ns,
// Ouster) / "time" (float s) / "timestamp" (double s) -> time relative to
// stamp (stamp = smallest absolute time for "timestamp", 0 otherwise); "ring" ->
// ring; "label" -> label; every other field (any TYPE/SIZE, COUNT > 1 split into
// name_0, name_1, ...) -> extras. "_" padding fields are skipped.
#include <string>
#include <string_view>

#include "sylva/io/cloud_file.hpp"

namespace sylva::io {

enum class PcdData { Ascii, Binary };

CloudFile read_pcd(const std::string& path);
CloudFile read_pcd_memory(std::string_view data, const std::string& source);
// Writes every field of the cloud atomically (x y z float32, float64 past 1e5 m).
void write_pcd(const std::string& path, const PointCloud& cloud, PcdData data = PcdData::Binary);

}  // namespace sylva::io
