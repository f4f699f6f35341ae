#pragma once
// `sylva info` for recordings: a ROS 2 bag (topics with type and message count, storage,
// time range) or an Ouster pcap (scans with point counts, IMU samples).
#include <string>

#include <nlohmann/json.hpp>

namespace sylva::ros {

bool is_recording(const std::string& path);  // .mcap, rosbag2 directory, .db3, .pcap
// `ouster_meta`: the sensor JSON for a pcap; empty = found beside it.
// `ouster_sensor`: which sensor of a capture holding several (read_ouster_pcap).
nlohmann::json describe_recording(const std::string& path, const std::string& ouster_meta = {},
                                  const std::string& ouster_sensor = {});
std::string format_recording_text(const nlohmann::json& info);

}  // namespace sylva::ros
