#pragma once
// A ROS 2 recording, whatever its storage: an .mcap file, a rosbag2 directory
// (metadata.yaml with sqlite3 .db3 or MCAP files), or a lone .db3 file.
#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace sylva::ros {

struct BagTopic {
  std::string name, type, serialization_format;
  std::uint64_t message_count = 0;
};

struct BagMessage {
  const BagTopic* topic = nullptr;
  std::int64_t log_time = 0;  // ns, the recorder's receive time
  std::string_view data;      // CDR bytes; valid during the callback only
};

class Bag {
 public:
  virtual ~Bag() = default;
  virtual const std::vector<BagTopic>& topics() const = 0;
  // Messages of the named topics (all when empty), in storage order.
  virtual void read(const std::set<std::string>& topics, const std::function<void(const BagMessage&)>& f) const = 0;
  // Storage facts for `sylva info`: format, files, index, compression, time range.
  virtual nlohmann::json storage() const = 0;
  const BagTopic* topic(const std::string& name) const;
};

// Throws sylva::Error when `path` is none of the three.
std::unique_ptr<Bag> open_bag(const std::string& path);
bool looks_like_bag(const std::string& path);

// Topics of a type (e.g. "sensor_msgs/msg/PointCloud2"). `requested` non-empty: that topic,
// checked to exist and have the type. Empty: the one topic of that type; none or several
// is an error that lists the candidates and names `option` (e.g. "--lidar-topic").
std::string pick_topic(const Bag& bag, const std::string& type, const std::string& requested, const std::string& option,
                       const std::string& context);

}  // namespace sylva::ros
