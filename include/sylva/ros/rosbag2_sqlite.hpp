#pragma once
// One rosbag2 sqlite3 file (.db3).
#include <cstdint>
#include <string>
#include <vector>

#include "sylva/ros/bag.hpp"

struct sqlite3;

namespace sylva::ros {

class SqliteBag : public Bag {
 public:
  explicit SqliteBag(const std::string& path);
  ~SqliteBag() override;
  SqliteBag(const SqliteBag&) = delete;
  SqliteBag& operator=(const SqliteBag&) = delete;
  const std::vector<BagTopic>& topics() const override { return topics_; }
  void read(const std::set<std::string>& topics, const std::function<void(const BagMessage&)>& f) const override;
  nlohmann::json storage() const override;
  std::int64_t start_time() const { return start_; }
  std::int64_t end_time() const { return end_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<std::int64_t> ids_;  // topics table ids, parallel to topics_
  std::vector<BagTopic> topics_;
  std::int64_t start_ = 0, end_ = 0;
};

}  // namespace sylva::ros
