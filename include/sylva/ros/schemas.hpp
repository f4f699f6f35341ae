#pragma once
// ros2msg schema texts of the messages sylva writes, dependencies appended the way
// rosbag2 stores them in MCAP ("=====...\nMSG: pkg/Type\n..."), so that Foxglove and
// other readers decode sylva's bags without a ROS installation.
#include <string>
#include <string_view>

namespace sylva::ros {

// Throws sylva::Error for a type sylva has no definition of.
std::string ros2msg_schema(std::string_view type);

}  // namespace sylva::ros
