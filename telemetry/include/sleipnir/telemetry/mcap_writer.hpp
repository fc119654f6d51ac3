#pragma once
// An MCAP file (https://mcap.dev/spec, major version 0), written from the specification:
//
//   <magic><Header><Data section: Schema, Channel and Message records in Chunks, each Chunk
//   followed by its Message Index records><Data End><Summary: Schemas, Channels, Statistics,
//   Chunk Indexes><Summary Offsets><Footer><magic>
//
// Chunks are uncompressed (compression "", which the format allows) and carry the CRC-32 of their
// records; Data End carries the CRC-32 of the data section and the Footer that of the summary.
// The file is written under a temporary name beside `path` and renamed to `path` only once
// close() has written the footer, so a run that dies leaves no truncated MCAP under that name.
// Checked against an independent reader (@mcap/core, tools/foxglove-check) in
// tests/telemetry/mcap_writer_test.cpp.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sleipnir/core/params.hpp"
#include "sleipnir/telemetry/message_sink.hpp"

namespace sleipnir::telemetry {

/// CRC-32 (IEEE 802.3, reflected, as zlib and MCAP compute it), continued from `crc` (0 to start).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

struct McapWriterOptions {
  int chunk_size_kib = 1024;  // a chunk is closed once its records reach this size

  static const core::ParamTable<McapWriterOptions>& params();
};

class McapWriter final : public MessageSink {
 public:
  /// Opens the temporary file beside `path`; throws core::InputError naming it when it cannot.
  explicit McapWriter(std::filesystem::path path, McapWriterOptions options = {});
  /// Without close(), removes the temporary file: nothing is left at `path`.
  ~McapWriter() override;
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema record (ids from 1); returns its id.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::string_view data);
  /// A channel record on `schema_id` (0: none); returns its id (from 1).
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// A message record; its log time and publish time are `log_time_ns`.
  void add_message(std::uint16_t channel_id, std::uint64_t log_time_ns, std::span<const std::uint8_t> data);

  // MessageSink: JSON messages with a JSON Schema (a schema is written once per name).
  std::uint32_t advertise(const ChannelSpec& channel) override;
  bool wants(std::uint32_t) const override { return true; }
  void write(std::uint32_t channel, std::uint64_t log_time_ns, std::string_view json) override;

  /// Writes the last chunk, the summary and the footer, and renames the file to its path.
  /// Throws core::InputError naming the path when a write fails.
  void close();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t message_count() const;
  /// Messages per topic so far.
  std::map<std::string, std::uint64_t> topic_counts() const;
  /// Bytes written to the file so far.
  std::uint64_t bytes_written() const;

 private:
  struct Channel {
    std::uint16_t schema_id = 0;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    std::uint64_t messages = 0;
  };
  struct Schema {
    std::string name, encoding, data;
  };
  struct ChunkIndex {
    std::uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0, index_length = 0, records_size = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };

  void emit(std::span<const std::uint8_t> bytes);  // to the file, counted in the data section's CRC until Data End
  void flush_chunk();
  void fail(const std::string& what) const;

  mutable std::mutex mutex_;
  std::filesystem::path path_, temp_path_;
  McapWriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::uint64_t position_ = 0;
  std::uint32_t data_crc_ = 0;
  bool in_data_section_ = true;

  std::vector<Schema> schemas_;                 // id = index + 1
  std::vector<Channel> channels_;               // id = index + 1
  std::map<std::string, std::uint16_t> schema_by_name_;

  std::vector<std::uint8_t> chunk_;  // the open chunk's records (schemas and channels as they are added, messages)
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // channel -> (log time, offset)
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;

  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t messages_ = 0, first_ns_ = 0, last_ns_ = 0;
};

}  // namespace sleipnir::telemetry
