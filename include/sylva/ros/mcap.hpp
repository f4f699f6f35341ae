#pragma once
// MCAP (mcap.dev spec v0): the container of rosbag2's default storage and of Foxglove.
// The reader takes chunked or unchunked files, zstd / lz4 / uncompressed chunks, and uses
// the summary (statistics, chunk indexes) when it is sound; without one, or when it is
// damaged, it scans the data section record by record. The writer produces chunked zstd
// files with message indexes, a summary (schemas, channels, statistics, chunk indexes) and
// summary offsets, written to a temp file and renamed on close().
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace sylva::ros {

struct McapSchema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct McapChannel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMessage {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;  // ns
  std::string_view data;                         // valid during the callback only
};

class McapReader {
 public:
  // Maps the whole file, then reads the summary if it is sound, else scans the file.
  explicit McapReader(const std::string& path);
  // From bytes in memory (tests); `source` names it in errors.
  McapReader(std::string bytes, std::string source);

  const std::map<std::uint16_t, McapSchema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, McapChannel>& channels() const { return channels_; }
  // Messages per channel: from the summary's statistics, or counted by the scan.
  const std::map<std::uint16_t, std::uint64_t>& message_counts() const { return counts_; }
  std::uint64_t start_time() const { return start_time_; }
  std::uint64_t end_time() const { return end_time_; }
  std::string profile() const { return profile_; }
  std::string library() const { return library_; }
  // "summary" when the index was used, "linear scan" otherwise.
  const std::string& index_used() const { return index_used_; }
  std::size_t chunks() const { return chunk_count_; }
  const std::set<std::string>& compressions() const { return compressions_; }
  std::size_t size_bytes() const { return data_.size(); }
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  // Calls f for every message of the given channels (all when empty), in file order.
  using Callback = std::function<void(const McapChannel&, const McapMessage&)>;
  void read_messages(const std::set<std::uint16_t>& channels, const Callback& f) const;

 private:
  struct ChunkRef {
    std::uint64_t offset = 0, length = 0;
    std::set<std::uint16_t> channels;  // from the message index offsets; empty = unknown
  };
  void open();
  bool read_summary();
  void scan(bool collect_only);
  void parse_records(std::string_view records, std::uint64_t base, bool in_chunk, const std::set<std::uint16_t>* want,
                     const Callback* f, bool count) const;

  std::string owned_;                    // bytes given in memory
  std::shared_ptr<const void> mapping_;  // or the file, mapped read-only
  std::string_view data_;
  std::string source_;
  // Decompressed chunk, reused: one allocation per reader, not per chunk.
  mutable std::unique_ptr<char[]> chunk_buf_;
  mutable std::size_t chunk_cap_ = 0;
  std::string profile_, library_, index_used_;
  mutable std::map<std::uint16_t, McapSchema> schemas_;
  mutable std::map<std::uint16_t, McapChannel> channels_;
  mutable std::map<std::uint16_t, std::uint64_t> counts_;
  std::vector<ChunkRef> chunk_refs_;
  mutable std::set<std::string> compressions_;
  mutable std::size_t chunk_count_ = 0;
  mutable std::uint64_t start_time_ = 0, end_time_ = 0;
  bool indexed_ = false;
};

enum class McapCompression { None, Zstd, Lz4 };

struct McapWriterOptions {
  McapCompression compression = McapCompression::Zstd;
  std::size_t chunk_size = 4 << 20;  // uncompressed bytes per chunk
  int zstd_level = 1;                // fast: bags are written while recording
  std::string profile = "ros2";
};

class McapWriter {
 public:
  McapWriter(const std::string& path, McapWriterOptions options = {});
  ~McapWriter();  // without close(), the temp file is removed and `path` untouched
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(const std::string& topic, std::uint16_t schema_id,
                            const std::string& message_encoding = "cdr",
                            const std::map<std::string, std::string>& metadata = {});
  // A ROS 2 topic: registers the ros2msg schema of `type` once and a cdr channel.
  std::uint16_t add_ros2_topic(const std::string& topic, const std::string& type);
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data,
             std::uint64_t publish_time_ns = 0);
  void close();

 private:
  void flush_chunk();
  void emit(std::string_view bytes);

  std::string path_, tmp_;
  McapWriterOptions opt_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  bool closed_ = false;
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  std::map<std::string, std::uint16_t> schema_by_type_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::uint64_t messages_ = 0, start_ = UINT64_MAX, end_ = 0;
  // The open chunk.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  std::vector<std::string> chunk_index_records_;
};

}  // namespace sylva::ros
