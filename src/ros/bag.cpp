#include "sylva/ros/bag.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/mcap_records.hpp"
#include "sylva/ros/rosbag2_sqlite.hpp"

namespace sylva::ros {
namespace fs = std::filesystem;
using nlohmann::json;

const BagTopic* Bag::topic(const std::string& name) const {
  for (const auto& t : topics())
    if (t.name == name) return &t;
  return nullptr;
}

namespace {

std::string zstd_decompress(std::string_view in, const std::string& where) {
  const unsigned long long n = ZSTD_getFrameContentSize(in.data(), in.size());
  if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN || n > (1ULL << 34))
    throw Error("not a zstd frame with a known size", where);
  std::string out(std::size_t(n), '\0');
  const std::size_t got = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(got) || got != n) throw Error("corrupt zstd data", where);
  return out;
}

class McapBag : public Bag {
 public:
  explicit McapBag(std::unique_ptr<McapReader> r, std::string path) : r_(std::move(r)), path_(std::move(path)) {
    for (const auto& [id, ch] : r_->channels()) {
      const auto s = r_->schemas().find(ch.schema_id);
      const auto n = r_->message_counts().find(id);
      topics_.push_back({ch.topic, s == r_->schemas().end() ? "" : s->second.name, ch.message_encoding,
                         n == r_->message_counts().end() ? 0 : n->second});
      channel_topic_[id] = topics_.size() - 1;
    }
  }
  const std::vector<BagTopic>& topics() const override { return topics_; }
  void read(const std::set<std::string>& topics, const std::function<void(const BagMessage&)>& f) const override {
    std::set<std::uint16_t> ids;
    for (const auto& [id, k] : channel_topic_)
      if (topics.empty() || topics.count(topics_[k].name)) ids.insert(id);
    if (ids.empty()) return;
    r_->read_messages(ids, [&](const McapChannel& ch, const McapMessage& m) {
      f(BagMessage{&topics_[channel_topic_.at(ch.id)], std::int64_t(m.log_time), m.data});
    });
  }
  json storage() const override {
    return {{"storage", "mcap"},
            {"files", {path_}},
            {"profile", r_->profile()},
            {"library", r_->library()},
            {"index", r_->index_used()},
            {"chunks", r_->chunks()},
            {"compression", r_->compressions()},
            {"start_time_ns", r_->start_time()},
            {"end_time_ns", r_->end_time()}};
  }

 private:
  std::unique_ptr<McapReader> r_;
  std::string path_;
  std::vector<BagTopic> topics_;
  std::map<std::uint16_t, std::size_t> channel_topic_;
};

// A rosbag2 directory: the storage files named by metadata.yaml, read one after the other.
class DirectoryBag : public Bag {
 public:
  explicit DirectoryBag(const std::string& dir) : dir_(dir) {
    const std::string meta_path = (fs::path(dir) / "metadata.yaml").string();
    YAML::Node info;
    try {
      info = YAML::Load(read_file(meta_path))["rosbag2_bagfile_information"];
    } catch (const YAML::Exception& e) {
      throw Error(std::string("bad metadata.yaml: ") + e.what(), meta_path);
    }
    if (!info) throw Error("metadata.yaml has no rosbag2_bagfile_information", meta_path);
    storage_id_ = info["storage_identifier"] ? info["storage_identifier"].as<std::string>() : "";
    const std::string mode = info["compression_mode"] ? info["compression_mode"].as<std::string>() : "";
    const std::string format = info["compression_format"] ? info["compression_format"].as<std::string>() : "";
    if (!mode.empty() && format != "zstd") throw Error("unsupported rosbag2 compression '" + format + "'", meta_path);
    message_compressed_ = mode == "MESSAGE";
    std::vector<std::string> files;
    if (info["relative_file_paths"])
      for (const auto& f : info["relative_file_paths"]) files.push_back(f.as<std::string>());
    if (files.empty()) throw Error("metadata.yaml lists no storage files", meta_path);
    for (const auto& f : files) {
      const std::string p = (fs::path(dir) / f).string();
      if (!fs::exists(p)) throw Error("storage file named in metadata.yaml is missing", p);
      if (mode == "FILE") {
        // The whole file is one zstd frame; MCAP is read from memory, sqlite needs a file.
        if (!p.ends_with(".mcap.zstd")) throw Error("file-compressed sqlite3 bags are not supported", p);
        parts_.push_back(std::make_unique<McapBag>(
            std::make_unique<McapReader>(zstd_decompress(read_file(p), p), p), p));
      } else {
        parts_.push_back(open_bag(p));
      }
      paths_.push_back(p);
    }
    for (const auto& part : parts_)
      for (const auto& t : part->topics()) {
        auto it = std::find_if(topics_.begin(), topics_.end(), [&](const BagTopic& x) { return x.name == t.name; });
        if (it == topics_.end()) topics_.push_back(t);
        else it->message_count += t.message_count;
      }
    // metadata.yaml's own counts, to report a disagreement with the storage.
    if (info["topics_with_message_count"])
      for (const auto& t : info["topics_with_message_count"])
        declared_[t["topic_metadata"]["name"].as<std::string>()] = t["message_count"].as<std::uint64_t>();
  }
  const std::vector<BagTopic>& topics() const override { return topics_; }
  void read(const std::set<std::string>& topics, const std::function<void(const BagMessage&)>& f) const override {
    for (const auto& part : parts_)
      part->read(topics, [&](const BagMessage& m) {
        BagMessage out = m;
        out.topic = topic(m.topic->name);
        if (!message_compressed_) return f(out);
        const std::string plain = zstd_decompress(m.data, dir_ + ": " + m.topic->name);
        out.data = plain;
        f(out);
      });
  }
  json storage() const override {
    json j = {{"storage", storage_id_}, {"files", paths_}, {"metadata", "metadata.yaml"}};
    if (parts_.size() == 1) {
      const json s = parts_[0]->storage();
      for (const char* k : {"index", "chunks", "compression", "start_time_ns", "end_time_ns", "profile", "library"})
        if (s.contains(k)) j[k] = s[k];
    }
    json mismatch = json::array();
    for (const auto& t : topics_)
      if (declared_.count(t.name) && declared_.at(t.name) != t.message_count)
        mismatch.push_back({{"topic", t.name}, {"metadata_yaml", declared_.at(t.name)}, {"storage", t.message_count}});
    if (!mismatch.empty()) j["metadata_count_mismatch"] = mismatch;
    return j;
  }

 private:
  std::string dir_, storage_id_;
  bool message_compressed_ = false;
  std::vector<std::unique_ptr<Bag>> parts_;
  std::vector<std::string> paths_;
  std::vector<BagTopic> topics_;
  std::map<std::string, std::uint64_t> declared_;
};

bool has_mcap_magic(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char head[mcap::kMagicSize] = {};
  f.read(head, sizeof head);
  return f.gcount() == std::streamsize(sizeof head) && std::equal(head, head + sizeof head, mcap::kMagic);
}

bool has_sqlite_magic(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char head[16] = {};
  f.read(head, sizeof head);
  return f.gcount() == 16 && std::string_view(head, 15) == "SQLite format 3";
}

}  // namespace

bool looks_like_bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return fs::is_regular_file(fs::path(path) / "metadata.yaml", ec);
  return has_mcap_magic(path) || fs::path(path).extension() == ".db3" || fs::path(path).extension() == ".mcap";
}

std::unique_ptr<Bag> open_bag(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("no such file or directory", path);
  if (fs::is_directory(path, ec)) {
    if (!fs::is_regular_file(fs::path(path) / "metadata.yaml", ec))
      throw Error("directory is not a rosbag2 bag (no metadata.yaml)", path);
    return std::make_unique<DirectoryBag>(path);
  }
  if (has_mcap_magic(path) || fs::path(path).extension() == ".mcap")
    return std::make_unique<McapBag>(std::make_unique<McapReader>(path), path);
  if (has_sqlite_magic(path) || fs::path(path).extension() == ".db3") {
    if (!has_sqlite_magic(path)) throw Error("not an sqlite3 database (bad magic)", path);
    return std::make_unique<SqliteBag>(path);
  }
  throw Error("not a ROS 2 bag (.mcap, .db3 or a directory with metadata.yaml)", path);
}

std::string pick_topic(const Bag& bag, const std::string& type, const std::string& requested, const std::string& option,
                       const std::string& context) {
  if (!requested.empty()) {
    const BagTopic* t = bag.topic(requested);
    if (!t) throw Error("the bag has no topic " + requested, context);
    if (t->type != type) throw Error("topic " + requested + " is " + t->type + ", not " + type, context);
    return requested;
  }
  std::vector<std::string> candidates;
  for (const auto& t : bag.topics())
    if (t.type == type) candidates.push_back(t.name);
  if (candidates.size() == 1) return candidates[0];
  if (candidates.empty()) return {};
  std::string list;
  for (const auto& c : candidates) list += (list.empty() ? "" : ", ") + c;
  throw Error("several " + type + " topics (" + list + "): choose one with " + option, context);
}

}  // namespace sylva::ros
