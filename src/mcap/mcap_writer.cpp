#include "mcap/mcap_writer.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace sag::mcap {
namespace {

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
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;
constexpr std::size_t kMessagePrefix = 2 + 4 + 8 + 8;  // channel id, sequence, log time, publish time
constexpr int kZstdLevel = 1;  // the recording thread keeps up with a run: level 1 compresses at ~3x level 3's speed

// Little-endian fields, appended byte by byte so that the layout does not depend on the host.
template <typename T>
void le(std::string& s, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    s.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
  }
}
void patch32(std::string& s, std::size_t at, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
void str(std::string& s, const std::string& v) {
  le<std::uint32_t>(s, static_cast<std::uint32_t>(v.size()));
  s += v;
}
void strMap(std::string& s, const std::map<std::string, std::string>& m) {
  const std::size_t at = s.size();
  le<std::uint32_t>(s, 0);  // byte length, patched below
  for (const auto& [k, v] : m) {
    str(s, k);
    str(s, v);
  }
  patch32(s, at, static_cast<std::uint32_t>(s.size() - at - 4));
}
// A whole record: opcode, content length, content.
std::string framed(std::uint8_t opcode, const std::string& body) {
  std::string r;
  r.reserve(9 + body.size());
  r.push_back(static_cast<char>(opcode));
  le<std::uint64_t>(r, body.size());
  r += body;
  return r;
}
const char* compressionName(Compression c) {
  switch (c) {
    case Compression::Zstd:
      return "zstd";
    case Compression::Lz4:
      return "lz4";
    case Compression::None:
      break;
  }
  return "";
}

}  // namespace

Writer::Writer(const std::string& path, const WriterOptions& opt) : path_(path), opt_(opt) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) fail("cannot open", errno);
  if (opt_.compression == Compression::Zstd && !(zstd_ = ZSTD_createCCtx())) {
    fail("cannot create a zstd context for", 0);
  }
  crc_ = crc32_z(0, nullptr, 0);
  put(kMagic, kMagicSize);
  scratch_.clear();
  str(scratch_, opt_.profile);
  str(scratch_, opt_.library);
  putRecord(kHeader, scratch_);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports the same error to whoever calls it
  }
  release();
}

void Writer::release() noexcept {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
  zstd_ = nullptr;
}

void Writer::fail(const std::string& what, int err) {
  release();  // a failed writer is closed: the destructor does not try again
  std::string msg = "mcap: " + what + " " + path_;
  if (err != 0) msg += std::string(": ") + std::strerror(err);
  throw std::runtime_error(msg);
}

void Writer::put(const void* p, std::size_t n) {
  if (std::fwrite(p, 1, n, file_) != n) fail("cannot write", errno);
  crc_ = crc32_z(crc_, static_cast<const Bytef*>(p), n);
  pos_ += n;
}

void Writer::putHead(std::uint8_t opcode, std::uint64_t length) {
  char head[9] = {static_cast<char>(opcode)};
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<char>((length >> (8 * i)) & 0xFF);
  put(head, sizeof(head));
}

void Writer::putRecord(std::uint8_t opcode, const std::string& body) {
  putHead(opcode, body.size());
  put(body.data(), body.size());
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (!file_) throw std::logic_error("mcap: addSchema on a closed writer of " + path_);
  if (schemas_.size() >= 0xFFFF) throw std::length_error("mcap: too many schemas in " + path_);
  if (encoding.empty() && !data.empty()) {  // the spec's self-describing schema has no data
    throw std::invalid_argument("mcap: schema " + name + " has data but no encoding, in " + path_);
  }
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  scratch_.clear();
  le<std::uint16_t>(scratch_, id);
  str(scratch_, name);
  str(scratch_, encoding);
  str(scratch_, data);  // uint32 length + bytes, as a string
  // Written at once, outside any chunk: it precedes every chunk that uses it, and the summary repeats it.
  schemas_.push_back(framed(kSchema, scratch_));
  put(schemas_.back().data(), schemas_.back().size());
  return id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (!file_) throw std::logic_error("mcap: addChannel on a closed writer of " + path_);
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("mcap: channel " + topic + " names schema " + std::to_string(schema_id) +
                                ", not added to " + path_);
  }
  if (channels_.size() >= 0xFFFF) throw std::length_error("mcap: too many channels in " + path_);
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  scratch_.clear();
  le<std::uint16_t>(scratch_, id);
  le<std::uint16_t>(scratch_, schema_id);
  str(scratch_, topic);
  str(scratch_, message_encoding);
  strMap(scratch_, metadata);
  channels_.emplace_back().record = framed(kChannel, scratch_);
  put(channels_.back().record.data(), channels_.back().record.size());
  return id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const void* data, std::size_t size) {
  if (!file_) throw std::logic_error("mcap: write on a closed writer of " + path_);
  if (channel_id == 0 || channel_id > channels_.size()) {
    throw std::invalid_argument("mcap: no channel " + std::to_string(channel_id) + " in " + path_);
  }
  // Log times need not be monotonic across channels: the chunk's and the file's time ranges are min/max.
  if (chunk_messages_ == 0) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);

  ChannelState& ch = channels_[channel_id - 1];
  ch.index.push_back(log_time_ns);
  ch.index.push_back(chunk_.size());  // the offset in the uncompressed chunk records
  ++ch.count;
  ++message_count_;
  ++chunk_messages_;
  chunk_.push_back(static_cast<char>(kMessage));
  le<std::uint64_t>(chunk_, kMessagePrefix + size);
  le<std::uint16_t>(chunk_, channel_id);
  le<std::uint32_t>(chunk_, sequence);
  le<std::uint64_t>(chunk_, log_time_ns);
  le<std::uint64_t>(chunk_, publish_time_ns);
  if (size > 0) chunk_.append(static_cast<const char*>(data), size);
  if (chunk_.size() >= opt_.chunk_size) flushChunk();
}

void Writer::flushChunk() {
  if (chunk_messages_ == 0) return;
  const std::size_t n = chunk_.size();
  const std::string* records = &chunk_;
  if (opt_.compression == Compression::Zstd) {
    compressed_.resize(ZSTD_compressBound(n));
    const std::size_t r = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(),
                                            chunk_.data(), n, kZstdLevel);
    if (ZSTD_isError(r)) fail(std::string("zstd: ") + ZSTD_getErrorName(r) + " in", 0);
    compressed_.resize(r);
    records = &compressed_;
  } else if (opt_.compression == Compression::Lz4) {
    // MCAP's "lz4" is the LZ4 frame format (not raw blocks); the content size lets a reader check it.
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = n;
    compressed_.resize(LZ4F_compressFrameBound(n, &prefs));
    const std::size_t r = LZ4F_compressFrame(compressed_.data(), compressed_.size(), chunk_.data(), n, &prefs);
    if (LZ4F_isError(r)) fail(std::string("lz4: ") + LZ4F_getErrorName(r) + " in", 0);
    compressed_.resize(r);
    records = &compressed_;
  }

  ChunkIndex& ci = chunks_.emplace_back();
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.offset = pos_;
  ci.compressed_size = records->size();
  ci.uncompressed_size = n;
  scratch_.clear();
  le<std::uint64_t>(scratch_, chunk_start_);
  le<std::uint64_t>(scratch_, chunk_end_);
  le<std::uint64_t>(scratch_, n);
  le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(
                                  crc32_z(crc32_z(0, nullptr, 0), reinterpret_cast<const Bytef*>(chunk_.data()), n)));
  str(scratch_, compressionName(opt_.compression));
  le<std::uint64_t>(scratch_, records->size());
  // The record's header and fields, then its records without another copy.
  putHead(kChunk, scratch_.size() + records->size());
  put(scratch_.data(), scratch_.size());
  put(records->data(), records->size());
  ci.length = pos_ - ci.offset;

  // One MessageIndex per channel in the chunk, right after it: an indexed reader finds them from the ChunkIndex.
  const std::uint64_t index_start = pos_;
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    ChannelState& ch = channels_[i];
    if (ch.index.empty()) continue;
    ci.index_offsets.emplace_back(static_cast<std::uint16_t>(i + 1), pos_);
    scratch_.clear();
    le<std::uint16_t>(scratch_, static_cast<std::uint16_t>(i + 1));
    le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(ch.index.size() * 8));
    for (std::uint64_t v : ch.index) le<std::uint64_t>(scratch_, v);
    putRecord(kMessageIndex, scratch_);
    ch.index.clear();  // keeps its capacity for the next chunk
  }
  ci.index_length = pos_ - index_start;
  chunk_.clear();
  chunk_messages_ = 0;
}

void Writer::addMetadata(const std::string& name, const std::map<std::string, std::string>& m) {
  if (!file_) throw std::logic_error("mcap: addMetadata on a closed writer of " + path_);
  scratch_.clear();
  str(scratch_, name);
  strMap(scratch_, m);
  // Metadata records live in the data section outside chunks; the summary indexes them.
  metadata_.push_back({name, pos_, 9 + scratch_.size()});
  putRecord(kMetadata, scratch_);
}

void Writer::putStatistics() {
  scratch_.clear();
  le<std::uint64_t>(scratch_, message_count_);
  le<std::uint16_t>(scratch_, static_cast<std::uint16_t>(schemas_.size()));
  le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(channels_.size()));
  le<std::uint32_t>(scratch_, 0);  // attachments
  le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(metadata_.size()));
  le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(chunks_.size()));
  le<std::uint64_t>(scratch_, start_time_);
  le<std::uint64_t>(scratch_, end_time_);
  const std::size_t counts_at = scratch_.size();
  le<std::uint32_t>(scratch_, 0);
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    if (channels_[i].count == 0) continue;
    le<std::uint16_t>(scratch_, static_cast<std::uint16_t>(i + 1));
    le<std::uint64_t>(scratch_, channels_[i].count);
  }
  patch32(scratch_, counts_at, static_cast<std::uint32_t>(scratch_.size() - counts_at - 4));
  putRecord(kStatistics, scratch_);
}

void Writer::putChunkIndexes() {
  for (const ChunkIndex& c : chunks_) {
    scratch_.clear();
    le<std::uint64_t>(scratch_, c.start_time);
    le<std::uint64_t>(scratch_, c.end_time);
    le<std::uint64_t>(scratch_, c.offset);
    le<std::uint64_t>(scratch_, c.length);
    le<std::uint32_t>(scratch_, static_cast<std::uint32_t>(c.index_offsets.size() * (2 + 8)));
    for (const auto& [channel, offset] : c.index_offsets) {
      le<std::uint16_t>(scratch_, channel);
      le<std::uint64_t>(scratch_, offset);
    }
    le<std::uint64_t>(scratch_, c.index_length);
    str(scratch_, compressionName(opt_.compression));
    le<std::uint64_t>(scratch_, c.compressed_size);
    le<std::uint64_t>(scratch_, c.uncompressed_size);
    putRecord(kChunkIndex, scratch_);
  }
}

void Writer::close() {
  if (!file_) return;
  flushChunk();
  scratch_.clear();
  le<std::uint32_t>(scratch_, crc_);  // the CRC of every byte from the leading magic up to here
  putRecord(kDataEnd, scratch_);

  const std::uint64_t summary_start = pos_;
  crc_ = crc32_z(0, nullptr, 0);
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t opcode, std::uint64_t start) {
    if (pos_ > start) groups.push_back({opcode, start, pos_ - start});
  };
  std::uint64_t start = pos_;
  for (const std::string& s : schemas_) put(s.data(), s.size());
  group(kSchema, start);
  start = pos_;
  for (const ChannelState& ch : channels_) put(ch.record.data(), ch.record.size());
  group(kChannel, start);

  start = pos_;
  putStatistics();
  group(kStatistics, start);

  start = pos_;
  for (const MetadataIndex& m : metadata_) {
    scratch_.clear();
    le<std::uint64_t>(scratch_, m.offset);
    le<std::uint64_t>(scratch_, m.length);
    str(scratch_, m.name);
    putRecord(kMetadataIndex, scratch_);
  }
  group(kMetadataIndex, start);

  start = pos_;
  putChunkIndexes();
  group(kChunkIndex, start);

  const std::uint64_t summary_offset_start = pos_;
  for (const Group& g : groups) {
    scratch_.clear();
    le<std::uint8_t>(scratch_, g.opcode);
    le<std::uint64_t>(scratch_, g.start);
    le<std::uint64_t>(scratch_, g.length);
    putRecord(kSummaryOffset, scratch_);
  }

  // The summary CRC covers the summary, its offsets and the Footer up to (not including) the CRC itself.
  scratch_.clear();
  scratch_.push_back(static_cast<char>(kFooter));
  le<std::uint64_t>(scratch_, 8 + 8 + 4);
  le<std::uint64_t>(scratch_, summary_start);
  le<std::uint64_t>(scratch_, summary_offset_start);
  put(scratch_.data(), scratch_.size());
  scratch_.clear();
  le<std::uint32_t>(scratch_, crc_);
  scratch_.append(kMagic, kMagicSize);
  put(scratch_.data(), scratch_.size());

  std::FILE* f = file_;
  file_ = nullptr;
  const int rc = std::fclose(f);  // flushes stdio's buffer: a full disk shows here
  if (rc != 0) fail("cannot close", errno);
  release();
}

}  // namespace sag::mcap
