#pragma once
// Camera calibration files for `sylva fuse` (docs/formats.md "Camera fusion").
#include <string>

#include "sylva/core/lie.hpp"
#include "sylva/fusion/fusion.hpp"

namespace sylva::fusion {

// Intrinsics: a YAML CameraModel (fx fy cx cy, optional width height distortion) or a text file of
// four numbers "fx fy cx cy" (RELLIS-3D camera_info.txt). width/height stay 0 when not given.
CameraModel read_intrinsics(const std::string& path);

// A rigid transform: YAML with `q: {w, x, y, z}` and `t: {x, y, z}` at the top or under the first
// key (RELLIS-3D transforms.yaml), or `T: [x, y, z, qx, qy, qz, qw]`. Throws sylva::Error naming the file.
SE3 read_transform(const std::string& path);

}  // namespace sylva::fusion
