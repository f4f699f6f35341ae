#include <algorithm>
#include <cstring>
#include <new>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"
#include "sylva/io/byte_reader.hpp"
#include "sylva/ros/mcap.hpp"
#include "sylva/ros/mcap_records.hpp"

namespace sylva::ros {
namespace {

// A bounds-checked walk over one record's body.
struct Cursor {
  const io::ByteReader& r;
  std::size_t pos, end;
  template <class T>
  T get(const char* what) {
    if (sizeof(T) > end - pos) r.require(r.size(), sizeof(T), what);  // throws, naming the field
    const T v = r.read<T>(pos, io::Endian::Little, what);
    pos += sizeof(T);
    return v;
  }
  std::string_view take(std::uint64_t n, const char* what) {
    if (n > end - pos)
      throw Error(std::string("MCAP record field '") + what + "' of " + std::to_string(n) +
                      " bytes runs past its record at offset " + std::to_string(pos),
                  r.source());
    const std::string_view v = r.bytes(pos, std::size_t(n), what);
    pos += std::size_t(n);
    return v;
  }
  std::string str(const char* what) { return std::string(take(get<std::uint32_t>(what), what)); }
  std::string_view bytes32(const char* what) { return take(get<std::uint32_t>(what), what); }
  std::string_view bytes64(const char* what) { return take(get<std::uint64_t>(what), what); }
  std::string_view rest() { return take(end - pos, "data"); }
};

// Into `buf` (grown as needed, never zero-filled); uncompressed chunks are not copied.
std::string_view decompress(std::string_view compression, std::string_view in, std::uint64_t size,
                            const std::string& where, std::unique_ptr<char[]>& buf, std::size_t& cap) {
  if (compression.empty()) {
    if (in.size() != size) throw Error("uncompressed chunk size does not match its record", where);
    return in;
  }
  if (size > (std::uint64_t(1) << 34)) throw Error("chunk claims an implausible size of " + std::to_string(size), where);
  // Check the claimed size against the compressed bytes before allocating for it (fuzzing: a
  // 2.5 kB file claimed 2.9 GB): zstd expands at most ~32768x (RLE blocks), LZ4 ~255x.
  if (compression == "zstd") {
    const unsigned long long n = ZSTD_getFrameContentSize(in.data(), in.size());  // first frame
    if (n == ZSTD_CONTENTSIZE_ERROR) throw Error("zstd: the chunk does not start with a zstd frame", where);
    if (n != ZSTD_CONTENTSIZE_UNKNOWN && n > size)
      throw Error("zstd frame holds " + std::to_string(n) + " bytes, the chunk record says " + std::to_string(size), where);
  }
  const std::uint64_t max_ratio = compression == "zstd" ? 32768 : 256;
  if (size / max_ratio > in.size())
    throw Error("chunk claims " + std::to_string(size) + " bytes from " + std::to_string(in.size()) + " compressed bytes", where);
  if (size > cap) {
    try {
      buf.reset(new char[std::size_t(size)]);
    } catch (const std::bad_alloc&) {
      throw Error("out of memory for a chunk of " + std::to_string(size) + " bytes", where);
    }
    cap = std::size_t(size);
  }
  char* out = buf.get();
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out, std::size_t(size), in.data(), in.size());
    if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n), where);
    if (n != size) throw Error("zstd chunk decompressed to " + std::to_string(n) + " bytes, expected " + std::to_string(size), where);
    return {out, std::size_t(size)};
  }
  if (compression == "lz4") {  // LZ4 frame format
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw Error("lz4: no context", where);
    std::size_t src_done = 0, dst_done = 0;
    std::size_t ret = 1;
    while (src_done < in.size() && dst_done < size && ret != 0) {
      std::size_t src_n = in.size() - src_done, dst_n = std::size_t(size) - dst_done;
      ret = LZ4F_decompress(ctx, out + dst_done, &dst_n, in.data() + src_done, &src_n, nullptr);
      if (LZ4F_isError(ret)) {
        LZ4F_freeDecompressionContext(ctx);
        throw Error(std::string("lz4: ") + LZ4F_getErrorName(ret), where);
      }
      if (src_n == 0 && dst_n == 0) break;
      src_done += src_n;
      dst_done += dst_n;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (dst_done != size) throw Error("lz4 chunk decompressed to " + std::to_string(dst_done) + " bytes, expected " + std::to_string(size), where);
    return {out, std::size_t(size)};
  }
  throw Error("unsupported chunk compression '" + std::string(compression) + "'", where);
}

// The file mapped read-only (no copy, no zero-fill); nullptr when mapping fails.
std::shared_ptr<const void> map_file(const std::string& path, std::size_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error("cannot open file", path);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size <= 0) {
    ::close(fd);
    return nullptr;
  }
  size = std::size_t(st.st_size);
  void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) return nullptr;
  return std::shared_ptr<const void>(p, [size](const void* q) { ::munmap(const_cast<void*>(q), size); });
}

}  // namespace

McapReader::McapReader(const std::string& path) : source_(path) {
  std::size_t size = 0;
  mapping_ = map_file(path, size);
  if (mapping_) {
    data_ = std::string_view(static_cast<const char*>(mapping_.get()), size);
  } else {
    owned_ = read_file(path);
    data_ = owned_;
  }
  open();
}

McapReader::McapReader(std::string bytes, std::string source) : owned_(std::move(bytes)), source_(std::move(source)) {
  data_ = owned_;
  open();
}

void McapReader::open() {
  const io::ByteReader r(data_, source_);
  if (data_.size() < mcap::kMagicSize || data_.compare(0, mcap::kMagicSize, mcap::kMagic, mcap::kMagicSize) != 0)
    throw Error("not an MCAP file (bad magic)", source_);
  if (data_.size() > mcap::kMagicSize && std::uint8_t(data_[mcap::kMagicSize]) == mcap::kHeader) {
    Cursor c{r, mcap::kMagicSize + 9, 0};
    c.end = c.pos + std::size_t(std::min<std::uint64_t>(r.read<std::uint64_t>(mcap::kMagicSize + 1, io::Endian::Little, "header length"),
                                                         data_.size() - c.pos));
    profile_ = c.str("profile");
    library_ = c.str("library");
  }
  try {
    indexed_ = read_summary();
  } catch (const Error&) {
    indexed_ = false;  // a damaged summary: the data section still holds everything
  }
  if (!indexed_) {
    schemas_.clear();
    channels_.clear();
    counts_.clear();
    chunk_refs_.clear();
    compressions_.clear();
    chunk_count_ = 0;
    start_time_ = end_time_ = 0;
    scan(true);
    index_used_ = "linear scan";
  } else {
    index_used_ = "summary";
  }
}

// Footer: opcode, length 20, summary_start, summary_offset_start, summary_crc; then the magic.
bool McapReader::read_summary() {
  const io::ByteReader r(data_, source_);
  const std::size_t footer_len = 1 + 8 + 20;
  if (data_.size() < 2 * mcap::kMagicSize + footer_len) return false;
  if (data_.compare(data_.size() - mcap::kMagicSize, mcap::kMagicSize, mcap::kMagic, mcap::kMagicSize) != 0) return false;
  const std::size_t footer = data_.size() - mcap::kMagicSize - footer_len;
  if (std::uint8_t(data_[footer]) != mcap::kFooter) return false;
  const std::uint64_t summary_start = r.read<std::uint64_t>(footer + 9);
  if (summary_start == 0 || summary_start >= footer) return false;
  bool have_stats = false;
  Cursor top{r, std::size_t(summary_start), footer};
  while (top.pos < top.end) {
    const auto op = top.get<std::uint8_t>("opcode");
    Cursor c{r, 0, 0};
    const std::string_view body = top.bytes64("record");
    c.pos = std::size_t(body.data() - data_.data());
    c.end = c.pos + body.size();
    if (op == mcap::kSchema) {
      McapSchema s;
      s.id = c.get<std::uint16_t>("schema id");
      s.name = c.str("schema name");
      s.encoding = c.str("schema encoding");
      s.data = std::string(c.bytes32("schema data"));
      schemas_[s.id] = std::move(s);
    } else if (op == mcap::kChannel) {
      McapChannel ch;
      ch.id = c.get<std::uint16_t>("channel id");
      ch.schema_id = c.get<std::uint16_t>("schema id");
      ch.topic = c.str("topic");
      ch.message_encoding = c.str("message encoding");
      channels_[ch.id] = std::move(ch);
    } else if (op == mcap::kStatistics) {
      c.get<std::uint64_t>("message count");
      c.get<std::uint16_t>("schema count");
      c.get<std::uint32_t>("channel count");
      c.get<std::uint32_t>("attachment count");
      c.get<std::uint32_t>("metadata count");
      chunk_count_ = c.get<std::uint32_t>("chunk count");
      start_time_ = c.get<std::uint64_t>("message start time");
      end_time_ = c.get<std::uint64_t>("message end time");
      const std::string_view m = c.bytes32("channel message counts");
      Cursor mc{r, std::size_t(m.data() - data_.data()), std::size_t(m.data() - data_.data()) + m.size()};
      while (mc.pos < mc.end) {
        const auto id = mc.get<std::uint16_t>("channel id");
        counts_[id] = mc.get<std::uint64_t>("message count");
      }
      have_stats = true;
    } else if (op == mcap::kChunkIndex) {
      ChunkRef ref;
      c.get<std::uint64_t>("message start time");
      c.get<std::uint64_t>("message end time");
      ref.offset = c.get<std::uint64_t>("chunk start offset");
      ref.length = c.get<std::uint64_t>("chunk length");
      const std::string_view m = c.bytes32("message index offsets");
      Cursor mc{r, std::size_t(m.data() - data_.data()), std::size_t(m.data() - data_.data()) + m.size()};
      while (mc.pos < mc.end) {
        ref.channels.insert(mc.get<std::uint16_t>("channel id"));
        mc.get<std::uint64_t>("message index offset");
      }
      c.get<std::uint64_t>("message index length");
      compressions_.insert(c.str("compression"));
      // A chunk index must point at a chunk record that lies inside the data section.
      if (ref.offset >= summary_start || ref.length > summary_start - ref.offset ||
          std::uint8_t(data_[std::size_t(ref.offset)]) != mcap::kChunk)
        throw Error("chunk index points outside the data section", source_);
      chunk_refs_.push_back(std::move(ref));
    }
  }
  if (!have_stats) return false;  // counts need a scan anyway
  for (const auto& [id, ch] : channels_)
    if (!schemas_.count(ch.schema_id) && ch.schema_id != 0) return false;
  std::sort(chunk_refs_.begin(), chunk_refs_.end(), [](const ChunkRef& a, const ChunkRef& b) { return a.offset < b.offset; });
  return true;
}

void McapReader::scan(bool collect_only) {
  const std::size_t start = mcap::kMagicSize;
  parse_records(data_.substr(start), start, false, nullptr, nullptr, collect_only);
}

void McapReader::parse_records(std::string_view records, std::uint64_t base, bool in_chunk,
                               const std::set<std::uint16_t>* want, const Callback* f, bool count) const {
  const io::ByteReader r(records, in_chunk ? source_ + ": chunk at offset " + std::to_string(base) : source_);
  Cursor top{r, 0, records.size()};
  while (top.pos < top.end) {
    const std::size_t at = top.pos;
    const auto op = top.get<std::uint8_t>("opcode");
    const std::uint64_t len = top.get<std::uint64_t>("record length");
    if (len > top.end - top.pos)
      throw Error("MCAP record (opcode " + std::to_string(op) + ") at offset " + std::to_string(base + at) + " is truncated: needs " +
                      std::to_string(len) + " bytes, " + std::to_string(top.end - top.pos) + " left",
                  source_);
    Cursor c{r, top.pos, top.pos + std::size_t(len)};
    top.pos = c.end;
    switch (op) {
      case mcap::kSchema: {
        McapSchema s;
        s.id = c.get<std::uint16_t>("schema id");
        s.name = c.str("schema name");
        s.encoding = c.str("schema encoding");
        s.data = std::string(c.bytes32("schema data"));
        schemas_.try_emplace(s.id, std::move(s));
        break;
      }
      case mcap::kChannel: {
        McapChannel ch;
        ch.id = c.get<std::uint16_t>("channel id");
        ch.schema_id = c.get<std::uint16_t>("schema id");
        ch.topic = c.str("topic");
        ch.message_encoding = c.str("message encoding");
        channels_.try_emplace(ch.id, std::move(ch));
        break;
      }
      case mcap::kMessage: {
        McapMessage m;
        m.channel_id = c.get<std::uint16_t>("channel id");
        m.sequence = c.get<std::uint32_t>("sequence");
        m.log_time = c.get<std::uint64_t>("log time");
        m.publish_time = c.get<std::uint64_t>("publish time");
        m.data = c.rest();
        const auto ch = channels_.find(m.channel_id);
        if (ch == channels_.end())
          throw Error("message on channel " + std::to_string(m.channel_id) + " before that channel is defined",
                      r.source());
        if (count) {
          ++counts_[m.channel_id];
          start_time_ = (start_time_ == 0 || m.log_time < start_time_) ? m.log_time : start_time_;
          end_time_ = std::max(end_time_, m.log_time);
        }
        if (f && (!want || want->empty() || want->count(m.channel_id))) (*f)(ch->second, m);
        break;
      }
      case mcap::kChunk: {
        if (in_chunk) throw Error("chunk inside a chunk", r.source());
        c.get<std::uint64_t>("message start time");
        c.get<std::uint64_t>("message end time");
        const auto size = c.get<std::uint64_t>("uncompressed size");
        const auto crc = c.get<std::uint32_t>("uncompressed crc");
        const std::string compression = c.str("compression");
        const std::string_view payload = c.bytes64("records");
        const std::string where = source_ + ": chunk at offset " + std::to_string(base + at);
        const std::string_view inner = decompress(compression, payload, size, where, chunk_buf_, chunk_cap_);
        if (crc != 0 && crc != ::crc32(0, reinterpret_cast<const Bytef*>(inner.data()), uInt(inner.size())))
          throw Error("chunk CRC mismatch (corrupt data)", where);
        if (count) {
          ++chunk_count_;
          compressions_.insert(compression);
        }
        parse_records(inner, base + at, true, want, f, count);
        break;
      }
      case mcap::kFooter:
        if (in_chunk) throw Error("footer inside a chunk", r.source());
        return;
      case mcap::kDataEnd:
        if (!in_chunk) return;  // the summary follows; it repeats what the data section said
        break;
      default: break;  // message indexes, attachments, metadata: not needed
    }
  }
}

void McapReader::read_messages(const std::set<std::uint16_t>& channels, const Callback& f) const {
  if (!indexed_ || chunk_refs_.empty()) {
    parse_records(data_.substr(mcap::kMagicSize), mcap::kMagicSize, false, &channels, &f, false);
    return;
  }
  for (const ChunkRef& ref : chunk_refs_) {
    if (!channels.empty() && !ref.channels.empty() &&
        std::none_of(ref.channels.begin(), ref.channels.end(), [&](std::uint16_t c) { return channels.count(c); }))
      continue;  // the chunk holds none of the wanted channels
    parse_records(data_.substr(std::size_t(ref.offset), std::size_t(ref.length)), ref.offset, false,
                  &channels, &f, false);
  }
}

}  // namespace sylva::ros
