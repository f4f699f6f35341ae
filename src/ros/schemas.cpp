#include "sylva/ros/schemas.hpp"

#include <map>
#include <set>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::ros {
namespace {

struct Def {
  const char* text;
  std::vector<const char*> deps;  // in the order they are appended
};

// The ROS 2 (Humble) field lists, comments left out.
const std::map<std::string_view, Def>& definitions() {
  static const std::map<std::string_view, Def> defs = {
      {"builtin_interfaces/Time", {"int32 sec\nuint32 nanosec\n", {}}},
      {"std_msgs/Header", {"builtin_interfaces/Time stamp\nstring frame_id\n", {"builtin_interfaces/Time"}}},
      {"geometry_msgs/Vector3", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Point", {"float64 x\nfloat64 y\nfloat64 z\n", {}}},
      {"geometry_msgs/Quaternion", {"float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n", {}}},
      {"geometry_msgs/Pose",
       {"Point position\nQuaternion orientation\n", {"geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/Transform",
       {"Vector3 translation\nQuaternion rotation\n", {"geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/TransformStamped",
       {"std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        {"std_msgs/Header", "geometry_msgs/Transform"}}},
      {"geometry_msgs/PoseStamped", {"std_msgs/Header header\nPose pose\n", {"std_msgs/Header", "geometry_msgs/Pose"}}},
      {"geometry_msgs/PoseWithCovariance",
       {"Pose pose\nfloat64[36] covariance\n", {"geometry_msgs/Pose"}}},
      {"geometry_msgs/Twist", {"Vector3 linear\nVector3 angular\n", {"geometry_msgs/Vector3"}}},
      {"geometry_msgs/TwistWithCovariance", {"Twist twist\nfloat64[36] covariance\n", {"geometry_msgs/Twist"}}},
      {"sensor_msgs/PointField",
       {"uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\nuint8 INT32   = 5\n"
        "uint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
        "string name\nuint32 offset\nuint8  datatype\nuint32 count\n",
        {}}},
      {"sensor_msgs/PointCloud2",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool    is_bigendian\n"
        "uint32  point_step\nuint32  row_step\nuint8[] data\nbool is_dense\n",
        {"std_msgs/Header", "sensor_msgs/PointField"}}},
      {"sensor_msgs/Imu",
       {"std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
        "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
        "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
        {"std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"}}},
      {"sensor_msgs/Image",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\n"
        "uint8[] data\n",
        {"std_msgs/Header"}}},
      {"sensor_msgs/CompressedImage",
       {"std_msgs/Header header\nstring format\nuint8[] data\n", {"std_msgs/Header"}}},
      {"sensor_msgs/RegionOfInterest",
       {"uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n", {}}},
      {"sensor_msgs/CameraInfo",
       {"std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\n"
        "float64[9]  k\nfloat64[9]  r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi\n",
        {"std_msgs/Header", "sensor_msgs/RegionOfInterest"}}},
      {"tf2_msgs/TFMessage",
       {"geometry_msgs/TransformStamped[] transforms\n", {"geometry_msgs/TransformStamped"}}},
      {"nav_msgs/Odometry",
       {"std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        {"std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"}}},
      {"nav_msgs/Path", {"std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                         {"std_msgs/Header", "geometry_msgs/PoseStamped"}}},
      {"std_msgs/MultiArrayDimension", {"string label\nuint32 size\nuint32 stride\n", {}}},
      {"std_msgs/MultiArrayLayout",
       {"MultiArrayDimension[] dim\nuint32 data_offset\n", {"std_msgs/MultiArrayDimension"}}},
      {"std_msgs/Float32MultiArray",
       {"MultiArrayLayout  layout\nfloat32[]         data\n", {"std_msgs/MultiArrayLayout"}}},
      {"grid_map_msgs/GridMapInfo",
       {"float64 resolution\nfloat64 length_x\nfloat64 length_y\ngeometry_msgs/Pose pose\n", {"geometry_msgs/Pose"}}},
      {"grid_map_msgs/GridMap",
       {"std_msgs/Header header\ngrid_map_msgs/GridMapInfo info\nstring[] layers\nstring[] basic_layers\n"
        "std_msgs/Float32MultiArray[] data\nuint16 outer_start_index\nuint16 inner_start_index\n",
        {"std_msgs/Header", "grid_map_msgs/GridMapInfo", "std_msgs/Float32MultiArray"}}},
  };
  return defs;
}

// Depth-first, each dependency once, as rosbag2's definition gatherer does.
void gather(std::string_view name, std::set<std::string_view>& seen, std::vector<std::string_view>& order) {
  const Def& d = definitions().at(name);
  for (const char* dep : d.deps)
    if (seen.insert(dep).second) {
      order.push_back(dep);
      gather(dep, seen, order);
    }
}

}  // namespace

std::string ros2msg_schema(std::string_view type) {
  // "sensor_msgs/msg/PointCloud2" -> "sensor_msgs/PointCloud2"
  std::string key(type);
  if (const auto p = key.find("/msg/"); p != std::string::npos) key.erase(p, 4);
  const auto it = definitions().find(key);
  if (it == definitions().end()) throw Error("no ros2msg definition for message type", std::string(type));
  std::string out = it->second.text;
  std::set<std::string_view> seen{it->first};
  std::vector<std::string_view> order;
  gather(it->first, seen, order);
  for (const auto dep : order) {
    out += "================================================================================\nMSG: ";
    out += dep;
    out += "\n";
    out += definitions().at(dep).text;
  }
  return out;
}

}  // namespace sylva::ros
