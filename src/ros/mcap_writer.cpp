#include <cstdio>
#include <filesystem>

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include "sylva/core/error.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/mcap_records.hpp"
#include "sylva/ros/schemas.hpp"

namespace sylva::ros {
namespace {

using io::append;

void put_str(std::string& out, std::string_view s) {
  append<std::uint32_t>(out, std::uint32_t(s.size()));
  out.append(s);
}

// opcode, uint64 length, body.
std::string record(std::uint8_t op, std::string_view body) {
  std::string r;
  r.reserve(body.size() + 9);
  r.push_back(char(op));
  append<std::uint64_t>(r, body.size());
  r.append(body);
  return r;
}

std::string schema_record(const McapSchema& s) {
  std::string b;
  append<std::uint16_t>(b, s.id);
  put_str(b, s.name);
  put_str(b, s.encoding);
  put_str(b, s.data);
  return record(mcap::kSchema, b);
}

std::string channel_record(const McapChannel& c) {
  std::string b, meta;
  append<std::uint16_t>(b, c.id);
  append<std::uint16_t>(b, c.schema_id);
  put_str(b, c.topic);
  put_str(b, c.message_encoding);
  for (const auto& [k, v] : c.metadata) {
    put_str(meta, k);
    put_str(meta, v);
  }
  put_str(b, meta);
  return record(mcap::kChannel, b);
}

std::string compress(McapCompression c, const std::string& in, int level, const char*& name) {
  std::string out;
  if (c == McapCompression::Zstd) {
    name = "zstd";
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
    if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (c == McapCompression::Lz4) {
    name = "lz4";
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    name = "";
    out = in;
  }
  return out;
}

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options)
    : path_(path), tmp_(path + ".sylva-tmp"), opt_(std::move(options)) {
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw Error("cannot create file", path);
  emit(std::string_view(mcap::kMagic, mcap::kMagicSize));
  std::string h;
  put_str(h, opt_.profile);
  put_str(h, "sylva " SYLVA_VERSION);
  emit(record(mcap::kHeader, h));
}

McapWriter::~McapWriter() {
  if (!closed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void McapWriter::emit(std::string_view bytes) {
  out_.write(bytes.data(), std::streamsize(bytes.size()));
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  McapSchema s{std::uint16_t(schemas_.size() + 1), name, encoding, data};  // id 0 means "no schema"
  schemas_.push_back(s);
  chunk_ += schema_record(s);  // in the chunk too, so a reader of the data section alone finds it
  return s.id;
}

std::uint16_t McapWriter::add_channel(const std::string& topic, std::uint16_t schema_id,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  McapChannel c{std::uint16_t(channels_.size()), schema_id, topic, message_encoding, metadata};
  channels_.push_back(c);
  chunk_ += channel_record(c);
  return c.id;
}

std::uint16_t McapWriter::add_ros2_topic(const std::string& topic, const std::string& type) {
  auto it = schema_by_type_.find(type);
  if (it == schema_by_type_.end()) it = schema_by_type_.emplace(type, add_schema(type, "ros2msg", ros2msg_schema(type))).first;
  return add_channel(topic, it->second, "cdr", {{"offered_qos_profiles", ""}});
}

void McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data,
                       std::uint64_t publish_time_ns) {
  if (channel_id >= channels_.size()) throw Error("write to an unknown MCAP channel " + std::to_string(channel_id), path_);
  std::string b;
  b.reserve(22);
  append<std::uint16_t>(b, channel_id);
  append<std::uint32_t>(b, sequence_[channel_id]++);
  append<std::uint64_t>(b, log_time_ns);
  append<std::uint64_t>(b, publish_time_ns ? publish_time_ns : log_time_ns);
  chunk_index_[channel_id].push_back({log_time_ns, chunk_.size()});
  chunk_.push_back(char(mcap::kMessage));
  append<std::uint64_t>(chunk_, b.size() + data.size());
  chunk_ += b;
  chunk_.append(data);
  ++counts_[channel_id];
  ++messages_;
  start_ = std::min(start_, log_time_ns);
  end_ = std::max(end_, log_time_ns);
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (chunk_.size() >= opt_.chunk_size) flush_chunk();
}

// Chunk record, then one message index per channel; the chunk index goes to the summary.
void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  const char* name = "";
  const std::string compressed = compress(opt_.compression, chunk_, opt_.zstd_level, name);
  std::string b;
  const std::uint64_t start = chunk_start_ == UINT64_MAX ? 0 : chunk_start_;
  append<std::uint64_t>(b, start);
  append<std::uint64_t>(b, chunk_end_);
  append<std::uint64_t>(b, chunk_.size());
  append<std::uint32_t>(b, std::uint32_t(::crc32(0, reinterpret_cast<const Bytef*>(chunk_.data()), uInt(chunk_.size()))));
  put_str(b, name);
  append<std::uint64_t>(b, compressed.size());
  b += compressed;
  const std::uint64_t chunk_offset = offset_;
  const std::string chunk = record(mcap::kChunk, b);
  emit(chunk);
  const std::uint64_t index_start = offset_;
  std::string offsets;
  for (const auto& [ch, entries] : chunk_index_) {
    append<std::uint16_t>(offsets, ch);
    append<std::uint64_t>(offsets, offset_);
    std::string mi, arr;
    append<std::uint16_t>(mi, ch);
    for (const auto& [t, off] : entries) {
      append<std::uint64_t>(arr, t);
      append<std::uint64_t>(arr, off);
    }
    put_str(mi, arr);
    emit(record(mcap::kMessageIndex, mi));
  }
  std::string ci;
  append<std::uint64_t>(ci, start);
  append<std::uint64_t>(ci, chunk_end_);
  append<std::uint64_t>(ci, chunk_offset);
  append<std::uint64_t>(ci, chunk.size());
  put_str(ci, offsets);
  append<std::uint64_t>(ci, offset_ - index_start);
  put_str(ci, name);
  append<std::uint64_t>(ci, compressed.size());
  append<std::uint64_t>(ci, chunk_.size());
  chunk_index_records_.push_back(record(mcap::kChunkIndex, ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
}

void McapWriter::close() {
  if (closed_) return;
  flush_chunk();
  std::string de;
  append<std::uint32_t>(de, 0);  // data section CRC not computed (allowed by the spec)
  emit(record(mcap::kDataEnd, de));
  const std::uint64_t summary_start = offset_;
  std::string summary_offsets;
  auto group = [&](std::uint8_t op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) emit(r);
    std::string so;
    so.push_back(char(op));
    append<std::uint64_t>(so, start);
    append<std::uint64_t>(so, offset_ - start);
    summary_offsets += record(mcap::kSummaryOffset, so);
  };
  std::vector<std::string> recs;
  for (const auto& s : schemas_) recs.push_back(schema_record(s));
  group(mcap::kSchema, recs);
  recs.clear();
  for (const auto& c : channels_) recs.push_back(channel_record(c));
  group(mcap::kChannel, recs);
  std::string st, counts;
  append<std::uint64_t>(st, messages_);
  append<std::uint16_t>(st, std::uint16_t(schemas_.size()));
  append<std::uint32_t>(st, std::uint32_t(channels_.size()));
  append<std::uint32_t>(st, 0);  // attachments
  append<std::uint32_t>(st, 0);  // metadata
  append<std::uint32_t>(st, std::uint32_t(chunk_index_records_.size()));
  append<std::uint64_t>(st, messages_ ? start_ : 0);
  append<std::uint64_t>(st, end_);
  for (const auto& [ch, n] : counts_) {
    append<std::uint16_t>(counts, ch);
    append<std::uint64_t>(counts, n);
  }
  put_str(st, counts);
  group(mcap::kStatistics, {record(mcap::kStatistics, st)});
  group(mcap::kChunkIndex, chunk_index_records_);
  const std::uint64_t summary_offset_start = offset_;
  emit(summary_offsets);
  std::string f;
  append<std::uint64_t>(f, summary_start);
  append<std::uint64_t>(f, summary_offset_start);
  append<std::uint32_t>(f, 0);  // summary CRC not computed
  emit(record(mcap::kFooter, f));
  emit(std::string_view(mcap::kMagic, mcap::kMagicSize));
  out_.flush();
  if (!out_) throw Error("write failed (disk full?)", path_);
  out_.close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw Error("cannot rename the finished bag into place: " + ec.message(), path_);
  closed_ = true;
}

}  // namespace sylva::ros
