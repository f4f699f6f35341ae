#pragma once
// The ROS 2 messages sylva reads and writes, as plain structs with the ROS field names,
// and one CDR decode/encode pair for all of them (messages.cpp walks each layout once
// for both directions, so reader and writer cannot disagree).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sylva::ros {

struct Time {  // builtin_interfaces/msg/Time
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
// Seconds as a double. Exact to the nanosecond's decimal when |t| < 2^53 ns (104 days),
// so a stamp written as "%.9f" text and one carried as sec/nanosec compare equal.
double to_seconds(const Time& t);
Time from_seconds(double s);
std::int64_t to_nanoseconds(const Time& t);
Time from_nanoseconds(std::int64_t ns);
double ns_to_seconds(std::int64_t ns);

struct Header {
  Time stamp;
  std::string frame_id;
};
struct Vector3 { double x = 0, y = 0, z = 0; };
struct Quaternion { double x = 0, y = 0, z = 0, w = 1; };
struct Pose { Vector3 position; Quaternion orientation; };  // position is a geometry_msgs/Point
struct Transform { Vector3 translation; Quaternion rotation; };
struct Twist { Vector3 linear, angular; };

struct PointField {
  enum : std::uint8_t { INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6, FLOAT32 = 7, FLOAT64 = 8 };
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

struct PointCloud2 {
  static constexpr const char* type = "sensor_msgs/msg/PointCloud2";
  Header header;
  std::uint32_t height = 1, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::string data;
  bool is_dense = true;
};

struct Imu {
  static constexpr const char* type = "sensor_msgs/msg/Imu";
  Header header;
  Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  Vector3 angular_velocity;
  std::array<double, 9> angular_velocity_covariance{};
  Vector3 linear_acceleration;
  std::array<double, 9> linear_acceleration_covariance{};
};

struct Image {
  static constexpr const char* type = "sensor_msgs/msg/Image";
  Header header;
  std::uint32_t height = 0, width = 0;
  std::string encoding;
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;
  std::string data;
};

struct CompressedImage {
  static constexpr const char* type = "sensor_msgs/msg/CompressedImage";
  Header header;
  std::string format;
  std::string data;
};

struct RegionOfInterest {
  std::uint32_t x_offset = 0, y_offset = 0, height = 0, width = 0;
  bool do_rectify = false;
};

struct CameraInfo {
  static constexpr const char* type = "sensor_msgs/msg/CameraInfo";
  Header header;
  std::uint32_t height = 0, width = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{}, r{};
  std::array<double, 12> p{};
  std::uint32_t binning_x = 0, binning_y = 0;
  RegionOfInterest roi;
};

struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Transform transform;
};

struct TFMessage {
  static constexpr const char* type = "tf2_msgs/msg/TFMessage";
  std::vector<TransformStamped> transforms;
};

struct PoseStamped {
  Header header;
  Pose pose;
};

struct PoseWithCovarianceStamped {
  static constexpr const char* type = "geometry_msgs/msg/PoseWithCovarianceStamped";
  Header header;
  Pose pose;
  std::array<double, 36> covariance{};
};

struct Odometry {
  static constexpr const char* type = "nav_msgs/msg/Odometry";
  Header header;
  std::string child_frame_id;
  Pose pose;
  std::array<double, 36> pose_covariance{};
  Twist twist;
  std::array<double, 36> twist_covariance{};
};

struct Path {
  static constexpr const char* type = "nav_msgs/msg/Path";
  Header header;
  std::vector<PoseStamped> poses;
};

struct MultiArrayDimension {
  std::string label;
  std::uint32_t size = 0, stride = 0;
};

struct Float32MultiArray {  // std_msgs/msg/Float32MultiArray
  std::vector<MultiArrayDimension> dim;
  std::uint32_t data_offset = 0;
  std::vector<float> data;
};

struct GridMap {  // grid_map_msgs/msg/GridMap (ROS 2: the header moved out of GridMapInfo)
  static constexpr const char* type = "grid_map_msgs/msg/GridMap";
  Header header;
  double resolution = 0, length_x = 0, length_y = 0;  // info
  Pose pose;                                           // info.pose: the map centre
  std::vector<std::string> layers, basic_layers;
  std::vector<Float32MultiArray> data;  // column-major, as grid_map stores it
  std::uint16_t outer_start_index = 0, inner_start_index = 0;
};

// Decodes a CDR message of type M; `context` names the topic or file for errors.
template <class M>
M decode(std::string_view cdr, const std::string& context);
// Little-endian CDR with the encapsulation header.
template <class M>
std::string encode(const M& msg);

// Reads just the std_msgs/Header at the start of a message (every stamped type).
Header decode_header(std::string_view cdr, const std::string& context);

}  // namespace sylva::ros
