#include "sleipnir/telemetry/mcap_writer.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "sleipnir/core/error.hpp"

namespace sleipnir::telemetry {

namespace fs = std::filesystem;

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const std::array<std::uint32_t, 256>& crc_table() {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// Little-endian serialisation of the spec's fixed-width types, strings, byte arrays and maps.
class Bytes {
 public:
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void str(std::string_view s) {
    u32(std::uint32_t(s.size()));
    raw(s);
  }
  void raw(std::string_view s) { b_.insert(b_.end(), s.begin(), s.end()); }
  void raw(std::span<const std::uint8_t> s) { b_.insert(b_.end(), s.begin(), s.end()); }
  void string_map(const std::map<std::string, std::string>& m) {
    Bytes inner;
    for (const auto& [k, v] : m) inner.str(k), inner.str(v);
    u32(std::uint32_t(inner.size()));
    raw(inner.span());
  }
  std::size_t size() const { return b_.size(); }
  std::span<const std::uint8_t> span() const { return b_; }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(std::uint8_t(v >> (8 * i)));
  }
  std::vector<std::uint8_t> b_;
};

// <opcode><uint64 content length><content>
Bytes record(std::uint8_t op, const Bytes& content) {
  Bytes r;
  r.u8(op);
  r.u64(content.size());
  r.raw(content.span());
  return r;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  const auto& t = crc_table();
  std::uint32_t c = ~crc;
  for (std::uint8_t b : bytes) c = t[(c ^ b) & 0xFFu] ^ (c >> 8);
  return ~c;
}

const core::ParamTable<McapWriterOptions>& McapWriterOptions::params() {
  using O = McapWriterOptions;
  static const auto t = core::ParamTable<O>().add(SLEIPNIR_PARAM(chunk_size_kib), "KiB", 16, 65536,
                                                   "an MCAP chunk is closed once its records reach this size");
  return t;
}

McapWriter::McapWriter(fs::path path, McapWriterOptions options)
    : path_(std::move(path)), options_(options) {
  temp_path_ = path_;
  temp_path_ += fmt::format(".partial-{}", ::getpid());
  if (path_.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path_.parent_path(), ec);
  }
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (!file_) throw core::InputError(path_.string(), "", fmt::format("cannot create the MCAP file: {}", std::strerror(errno)));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  emit(kMagic);
  Bytes header;
  header.str("");  // no well-known profile: JSON messages with JSON Schemas
  header.str("sleipnir 0.1.0");
  emit(record(kHeader, header).span());
}

McapWriter::~McapWriter() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void McapWriter::fail(const std::string& what) const {
  throw core::InputError(path_.string(), "", fmt::format("{}: {}", what, std::strerror(errno)));
}

void McapWriter::emit(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("writing the MCAP file failed");
  if (in_data_section_) data_crc_ = crc32(bytes, data_crc_);
  position_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, std::string_view data) {
  std::lock_guard lock(mutex_);
  schemas_.push_back({name, encoding, std::string(data)});
  const auto id = std::uint16_t(schemas_.size());
  Bytes s;
  s.u16(id);
  s.str(name);
  s.str(encoding);
  s.u32(std::uint32_t(data.size()));
  s.raw(data);
  const auto r = record(kSchema, s);
  chunk_.insert(chunk_.end(), r.span().begin(), r.span().end());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  std::lock_guard lock(mutex_);
  channels_.push_back({schema_id, topic, message_encoding, metadata, 0});
  const auto id = std::uint16_t(channels_.size());
  Bytes c;
  c.u16(id);
  c.u16(schema_id);
  c.str(topic);
  c.str(message_encoding);
  c.string_map(metadata);
  const auto r = record(kChannel, c);
  chunk_.insert(chunk_.end(), r.span().begin(), r.span().end());
  return id;
}

void McapWriter::add_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::span<const std::uint8_t> data) {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  Channel& ch = channels_.at(std::size_t(channel_id) - 1);
  Bytes m;
  m.u8(kMessage);
  m.u64(2 + 4 + 8 + 8 + data.size());
  m.u16(channel_id);
  m.u32(std::uint32_t(ch.messages));  // sequence: the channel's count
  m.u64(log_time_ns);
  m.u64(log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_.insert(chunk_.end(), m.span().begin(), m.span().end());
  chunk_.insert(chunk_.end(), data.begin(), data.end());
  chunk_start_ns_ = chunk_has_messages_ ? std::min(chunk_start_ns_, log_time_ns) : log_time_ns;
  chunk_end_ns_ = chunk_has_messages_ ? std::max(chunk_end_ns_, log_time_ns) : log_time_ns;
  first_ns_ = messages_ > 0 ? std::min(first_ns_, log_time_ns) : log_time_ns;
  last_ns_ = messages_ > 0 ? std::max(last_ns_, log_time_ns) : log_time_ns;
  chunk_has_messages_ = true;
  ++ch.messages;
  ++messages_;
  if (chunk_.size() >= std::size_t(options_.chunk_size_kib) * 1024) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ix;
  ix.start_ns = chunk_has_messages_ ? chunk_start_ns_ : 0;
  ix.end_ns = chunk_has_messages_ ? chunk_end_ns_ : 0;
  ix.offset = position_;
  ix.records_size = chunk_.size();
  Bytes head;
  head.u64(ix.start_ns);
  head.u64(ix.end_ns);
  head.u64(chunk_.size());  // uncompressed size
  head.u32(crc32(chunk_));
  head.str("");  // no compression
  head.u64(chunk_.size());
  Bytes prefix;
  prefix.u8(kChunk);
  prefix.u64(head.size() + chunk_.size());
  emit(prefix.span());
  emit(head.span());
  emit(chunk_);
  ix.length = position_ - ix.offset;
  // The Message Index records, one per channel with messages in the chunk, in time order.
  const std::uint64_t index_start = position_;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end());
    Bytes mi;
    mi.u16(channel);
    mi.u32(std::uint32_t(entries.size() * 16));
    for (const auto& [t, off] : entries) mi.u64(t), mi.u64(off);
    ix.index_offsets[channel] = position_;
    emit(record(kMessageIndex, mi).span());
  }
  ix.index_length = position_ - index_start;
  chunk_indexes_.push_back(std::move(ix));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

std::uint32_t McapWriter::advertise(const ChannelSpec& channel) {
  std::uint16_t schema = 0;
  {
    std::lock_guard lock(mutex_);
    if (auto it = schema_by_name_.find(channel.schema_name); it != schema_by_name_.end()) schema = it->second;
  }
  if (schema == 0) {
    schema = add_schema(channel.schema_name, "jsonschema", channel.schema_json);
    std::lock_guard lock(mutex_);
    schema_by_name_[channel.schema_name] = schema;
  }
  return add_channel(schema, channel.topic, "json");
}

void McapWriter::write(std::uint32_t channel, std::uint64_t log_time_ns, std::string_view json) {
  add_message(std::uint16_t(channel), log_time_ns,
              std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()));
}

void McapWriter::close() {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  flush_chunk();
  Bytes data_end;
  data_end.u32(data_crc_);
  in_data_section_ = false;
  emit(record(kDataEnd, data_end).span());

  // The summary, grouped by opcode: schemas, channels, statistics, chunk indexes.
  const std::uint64_t summary_start = position_;
  std::uint32_t summary_crc = 0;
  auto summary = [&](const Bytes& r) {
    summary_crc = crc32(r.span(), summary_crc);
    emit(r.span());
  };
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, std::uint64_t start) {
    if (position_ > start) groups.push_back({op, start, position_ - start});
  };
  std::uint64_t start = position_;
  for (std::size_t i = 0; i < schemas_.size(); ++i) {
    Bytes s;
    s.u16(std::uint16_t(i + 1));
    s.str(schemas_[i].name);
    s.str(schemas_[i].encoding);
    s.u32(std::uint32_t(schemas_[i].data.size()));
    s.raw(schemas_[i].data);
    summary(record(kSchema, s));
  }
  group(kSchema, start);
  start = position_;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    Bytes c;
    c.u16(std::uint16_t(i + 1));
    c.u16(channels_[i].schema_id);
    c.str(channels_[i].topic);
    c.str(channels_[i].encoding);
    c.string_map(channels_[i].metadata);
    summary(record(kChannel, c));
  }
  group(kChannel, start);
  start = position_;
  {
    Bytes st;
    st.u64(messages_);
    st.u16(std::uint16_t(schemas_.size()));
    st.u32(std::uint32_t(channels_.size()));
    st.u32(0);  // attachments
    st.u32(0);  // metadata
    st.u32(std::uint32_t(chunk_indexes_.size()));
    st.u64(first_ns_);
    st.u64(last_ns_);
    Bytes counts;
    for (std::size_t i = 0; i < channels_.size(); ++i) counts.u16(std::uint16_t(i + 1)), counts.u64(channels_[i].messages);
    st.u32(std::uint32_t(counts.size()));
    st.raw(counts.span());
    summary(record(kStatistics, st));
  }
  group(kStatistics, start);
  start = position_;
  for (const auto& ix : chunk_indexes_) {
    Bytes c;
    c.u64(ix.start_ns);
    c.u64(ix.end_ns);
    c.u64(ix.offset);
    c.u64(ix.length);
    Bytes offsets;
    for (const auto& [channel, offset] : ix.index_offsets) offsets.u16(channel), offsets.u64(offset);
    c.u32(std::uint32_t(offsets.size()));
    c.raw(offsets.span());
    c.u64(ix.index_length);
    c.str("");
    c.u64(ix.records_size);  // compressed size: the records as stored
    c.u64(ix.records_size);
    summary(record(kChunkIndex, c));
  }
  group(kChunkIndex, start);

  const std::uint64_t summary_offset_start = position_;
  for (const auto& g : groups) {
    Bytes so;
    so.u8(g.op);
    so.u64(g.start);
    so.u64(g.length);
    summary(record(kSummaryOffset, so));
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to itself.
  Bytes footer;
  footer.u8(kFooter);
  footer.u64(8 + 8 + 4);
  footer.u64(summary_start);
  footer.u64(summary_offset_start);
  footer.u32(crc32(footer.span(), summary_crc));
  emit(footer.span());
  emit(kMagic);

  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) fail("writing the MCAP file failed");
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) fail("writing the MCAP file failed");
  std::error_code ec;
  fs::rename(temp_path_, path_, ec);
  if (ec) {
    fs::remove(temp_path_, ec);
    throw core::InputError(path_.string(), "", "cannot rename the finished MCAP file into place");
  }
  closed_ = true;
}

std::uint64_t McapWriter::message_count() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

std::map<std::string, std::uint64_t> McapWriter::topic_counts() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::uint64_t> out;
  for (const auto& c : channels_) out[c.topic] += c.messages;
  return out;
}

std::uint64_t McapWriter::bytes_written() const {
  std::lock_guard lock(mutex_);
  return position_ + chunk_.size();
}

}  // namespace sleipnir::telemetry
