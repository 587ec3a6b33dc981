// A small writer of MCAP files (https://mcap.dev/spec): chunked messages (zstd, lz4 frames or none) with their
// message indexes, and a summary (schemas, channels, statistics, metadata and chunk indexes, summary offsets) so that
// an indexed reader (Foxglove, the mcap CLI, @mcap/core) can seek by time. Writes from one thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace sag::mcap {

enum class Compression { None, Zstd, Lz4 };

struct WriterOptions {
  Compression compression = Compression::Zstd;
  std::size_t chunk_size = 1 << 20;  // uncompressed bytes per chunk: a chunk is closed once it holds at least this
  std::string profile;
  std::string library = "sag";
};

class Writer {
 public:
  // Opens (truncates) `path` and writes the magic and the Header; throws std::runtime_error naming the path.
  Writer(const std::string& path, const WriterOptions& opt);
  ~Writer();  // closes if still open; errors are swallowed (call close() to see them)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids from 1. An empty encoding is the spec's "self-describing" schema (its data must be empty).
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  // schema_id 0: a schemaless channel (the spec allows it, e.g. for "json").
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             const void* data, std::size_t size);
  void addMetadata(const std::string& name, const std::map<std::string, std::string>& m);
  // Writes the open chunk, DataEnd, the summary, the summary offsets, the Footer and the closing magic.
  void close();
  std::uint64_t messageCount() const { return message_count_; }

 private:
  struct ChannelState {
    std::string record;  // the Channel record's bytes, repeated in the summary
    std::uint64_t count = 0;
    std::vector<std::uint64_t> index;  // this chunk's (log time, offset) pairs, flattened; kept across chunks
  };
  struct MetadataIndex {
    std::string name;
    std::uint64_t offset, length;
  };
  struct ChunkIndex {
    std::uint64_t start_time, end_time, offset, length, index_length, compressed_size, uncompressed_size;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
  };

  void put(const void* p, std::size_t n);
  void putHead(std::uint8_t opcode, std::uint64_t length);
  void putRecord(std::uint8_t opcode, const std::string& body);
  void flushChunk();
  void putStatistics();    // the summary's Statistics record
  void putChunkIndexes();  // the summary's ChunkIndex records
  void release() noexcept;
  [[noreturn]] void fail(const std::string& what, int err);

  std::string path_;
  WriterOptions opt_;
  std::FILE* file_ = nullptr;
  std::uint64_t pos_ = 0;
  std::uint32_t crc_ = 0;             // running CRC of the section being written (data, then summary)
  std::vector<std::string> schemas_;  // Schema records
  std::vector<ChannelState> channels_;
  std::vector<MetadataIndex> metadata_;
  std::vector<ChunkIndex> chunks_;
  std::string chunk_, compressed_, scratch_;  // reused across chunks and records
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0, chunk_messages_ = 0;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  void* zstd_ = nullptr;  // ZSTD_CCtx, kept across chunks
};

}  // namespace sag::mcap
