// CDR messages: the first byte picks the type, the rest is the serialised message.
// PointCloud2 also goes through to_point_cloud (any field layout, datatype, byte order).
#include "fuzz_util.hpp"
#include "sylva/ros/messages.hpp"
#include "sylva/ros/pointcloud2.hpp"

using namespace sylva::ros;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view m = sylva::fuzz::bytes(data + 1, size - 1);
  sylva::fuzz::expect_sylva_error_only([&] {
    switch (data[0] % 10) {
      case 0: to_point_cloud(decode<PointCloud2>(m, "fuzz"), "fuzz"); break;
      case 1: decode<Imu>(m, "fuzz"); break;
      case 2: decode<Image>(m, "fuzz"); break;
      case 3: decode<CompressedImage>(m, "fuzz"); break;
      case 4: decode<CameraInfo>(m, "fuzz"); break;
      case 5: decode<TFMessage>(m, "fuzz"); break;
      case 6: decode<Odometry>(m, "fuzz"); break;
      case 7: decode<Path>(m, "fuzz"); break;
      case 8: decode<GridMap>(m, "fuzz"); break;
      default: decode_header(m, "fuzz"); break;
    }
  });
  return 0;
}
