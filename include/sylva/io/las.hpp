#pragma once
// ASPRS LAS 1.0-1.4, uncompressed, point data formats 0-3 and 6-8 (read only).
//
// Mapping into PointCloud: xyz = record * scale + offset (double); intensity =
// the raw uint16 intensity; time = GPS time - stamp, stamp = the smallest GPS time
// (formats with GPS time only). ASPRS classification is *not* a sylva class id, so
// it goes to extras["classification"] (formats 0-3: low 5 bits; 6-8: full byte),
// with extras "return_number", "number_of_returns", "scan_angle" (degrees),
// "user_data", "point_source_id", "red"/"green"/"blue" (and "nir") when present.
// Each field of the LAS extra-bytes VLR (LASF_Spec, record 4) becomes an extra
// of its own name with its scale/offset applied (e.g. lidR's "treeID"); a value
// equal to the field's declared no-data value becomes NaN (lidR_MixedConifer
// marks "no tree" with DBL_MAX).
#include <string>
#include <string_view>

#include "sylva/io/cloud_file.hpp"

namespace sylva::io {

CloudFile read_las(const std::string& path);
// Same, from bytes in memory; `source` names them in errors (fuzz entry point).
CloudFile read_las_memory(std::string_view data, const std::string& source);

}  // namespace sylva::io
