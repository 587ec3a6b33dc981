// The MCAP writer (src/mcap/) against the reference reader: tests/mcap/check_mcap.mjs opens each file with @mcap/core's
// indexed and streaming readers, validates the JSON messages against their Foxglove JSON schemas and dumps messages
// back, so that every record, index and CRC is checked by code other than ours.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap/mcap_writer.h"
#include "support/mcap_check.h"

namespace fs = std::filesystem;
using nlohmann::json;
using sag::mcap::Compression;

namespace {

std::string sourceRoot() { return SAG_SOURCE_ROOT; }

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

json stamp(std::uint64_t ns) { return {{"sec", ns / 1000000000}, {"nsec", ns % 1000000000}}; }

using Checked = sag::test::McapCheck;

Checked check(const std::string& file, const std::vector<std::string>& args = {}) {
  return sag::test::runMcapChecker(file, args);
}

// What a test wrote, to compare with what the checker read back.
struct Written {
  std::map<std::string, std::uint64_t> count, first, last;
  std::vector<std::string> images, raws, logs;  // image bytes (before base64), raw payloads, log JSON texts
  std::uint64_t messages = 0;
};

// A log with four channels at different rates whose log times interleave (not monotonic across channels, monotonic
// on each): foxglove.Log, CompressedImage and FrameTransforms as JSON with their JSON schemas, and a schemaless channel
// of binary payloads. `bad_log`: that /log message breaks its schema (a level outside the enum).
Written writeLog(const std::string& path, Compression compression, std::size_t chunk_size, int steps = 400,
                 int bad_log = -1) {
  sag::mcap::WriterOptions opt;
  opt.compression = compression;
  opt.chunk_size = chunk_size;
  opt.profile = "sag-test";
  sag::mcap::Writer w(path, opt);
  const std::string dir = sourceRoot() + "/config/foxglove/schemas/";
  const auto log_s = w.addSchema("foxglove.Log", "jsonschema", readFile(dir + "Log.json"));
  const auto img_s = w.addSchema("foxglove.CompressedImage", "jsonschema", readFile(dir + "CompressedImage.json"));
  const auto tf_s = w.addSchema("foxglove.FrameTransforms", "jsonschema", readFile(dir + "FrameTransforms.json"));
  const auto tf = w.addChannel(tf_s, "/tf", "json");
  const auto img = w.addChannel(img_s, "/camera/image", "json", {{"frame_id", "camera"}});
  const auto log = w.addChannel(log_s, "/log", "json");
  const auto raw = w.addChannel(0, "/raw", "application/octet-stream");  // schema_id 0: no schema
  w.addMetadata("sag", {{"robot", "hyqreal_gen3"}, {"seed", "0"}});

  Written out;
  std::uint32_t rng = 12345;
  auto next = [&] { return rng = rng * 1664525u + 1013904223u; };
  auto put = [&](std::uint16_t ch, const std::string& topic, std::uint64_t t, const std::string& data) {
    w.write(ch, static_cast<std::uint32_t>(out.count[topic]), t, t + 1000, data.data(), data.size());
    if (out.count[topic]++ == 0) out.first[topic] = t;
    out.last[topic] = t;
    ++out.messages;
  };
  const std::uint64_t t0 = 1'700'000'000'000'000'000ull;  // beyond 2^53: the checker must keep every digit
  for (int k = 0; k < steps; ++k) {
    const std::uint64_t t = t0 + k * 10'000'000ull;
    json tfm = {{"transforms", json::array()}};
    for (const char* child : {"base", "camera"}) {
      tfm["transforms"].push_back({{"timestamp", stamp(t)},
                                   {"parent_frame_id", "world"},
                                   {"child_frame_id", child},
                                   {"translation", {{"x", 0.01 * k}, {"y", 0.0}, {"z", 0.5}}},
                                   {"rotation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}});
    }
    put(tf, "/tf", t, tfm.dump());
    if (k % 3 == 0) {  // ~33 Hz images, stamped 5 ms before the transform just written
      std::string bytes(1500 + next() % 1000, '\0');
      for (std::size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = static_cast<char>(i < bytes.size() / 2 ? next() >> 24 : i % 7);
      out.images.push_back(bytes);
      json m = {
          {"timestamp", stamp(t - 5'000'000)}, {"frame_id", "camera"}, {"data", base64(bytes)}, {"format", "jpeg"}};
      put(img, "/camera/image", t - 5'000'000, m.dump());
    }
    if (k % 7 == 0) {
      const int i = static_cast<int>(out.logs.size());
      json m = {{"timestamp", stamp(t + 3'000'000)},      {"level", i == bad_log ? 9 : 2},
                {"message", "step " + std::to_string(k)}, {"name", "sag"},
                {"file", "test_mcap_writer.cpp"},         {"line", 1 + k}};
      out.logs.push_back(m.dump());
      put(log, "/log", t + 3'000'000, out.logs.back());
    }
    std::string payload(16 + k % 40, '\0');
    for (char& c : payload) c = static_cast<char>(next() >> 24);
    out.raws.push_back(payload);
    put(raw, "/raw", t - 8'000'000, payload);
  }
  EXPECT_EQ(w.messageCount(), out.messages);
  w.close();
  return out;
}

class McapWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) / ("sag-test-mcap-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

const json* channel(const json& out, const std::string& topic) {
  for (const json& c : out["channels"]) {
    if (c["topic"] == topic) return &c;
  }
  return nullptr;
}

void expectValid(const Checked& c, const Written& w, const std::string& compression) {
  ASSERT_FALSE(c.out.is_discarded()) << c.text;
  EXPECT_EQ(c.exit_code, 0) << c.text;
  EXPECT_TRUE(c.out["ok"].get<bool>()) << c.text;
  EXPECT_TRUE(c.out["errors"].empty()) << c.text;
  EXPECT_EQ(c.out["library"], "sag");
  EXPECT_EQ(c.out["profile"], "sag-test");
  EXPECT_GT(c.out["chunks"].get<int>(), 1);
  EXPECT_EQ(c.out["compression"], json::array({compression}));
  EXPECT_TRUE(c.out["statistics_match"].get<bool>()) << c.text;
  EXPECT_TRUE(c.out["data_section_crc_ok"].get<bool>()) << c.text;
  EXPECT_EQ(c.out["message_count"].get<std::uint64_t>(), w.messages);
  EXPECT_EQ(c.out["stream_message_count"].get<std::uint64_t>(), w.messages);
  EXPECT_EQ(c.out["metadata_count"], 1);
  ASSERT_EQ(c.out["channels"].size(), 4u);
  for (const auto& [topic, n] : w.count) {
    const json* ch = channel(c.out, topic);
    ASSERT_NE(ch, nullptr) << topic;
    EXPECT_EQ((*ch)["count"].get<std::uint64_t>(), n) << topic;
    EXPECT_EQ((*ch)["first_ns"].get<std::uint64_t>(), w.first.at(topic)) << topic;
    EXPECT_EQ((*ch)["last_ns"].get<std::uint64_t>(), w.last.at(topic)) << topic;
    EXPECT_TRUE((*ch)["monotonic"].get<bool>()) << topic;
    EXPECT_EQ((*ch)["invalid"], 0) << topic;
  }
  EXPECT_EQ((*channel(c.out, "/camera/image"))["schema"], "foxglove.CompressedImage");
  EXPECT_EQ((*channel(c.out, "/raw"))["schema"], nullptr);
  EXPECT_EQ((*channel(c.out, "/raw"))["message_encoding"], "application/octet-stream");
}

struct Case {
  Compression compression;
  const char* name;
};

class McapWriterCompression : public McapWriterTest, public ::testing::WithParamInterface<Case> {};

TEST_P(McapWriterCompression, TheReferenceReaderReadsEveryMessageBack) {
  const std::string path = file(std::string("log-") + (*GetParam().name ? GetParam().name : "none") + ".mcap");
  const Written w = writeLog(path, GetParam().compression, 16 * 1024);
  std::cout << "[ size     ] " << (*GetParam().name ? GetParam().name : "none") << ": " << fs::file_size(path)
            << " bytes, " << w.messages << " messages\n";
  const std::string img = file("image5.bin"), raw = file("raw7.bin"), log = file("log2.json");
  const Checked c =
      check(path, {"--dump", "/camera/image:5:" + img, "--dump", "/raw:7:" + raw, "--dump", "/log:2:" + log});
  expectValid(c, w, GetParam().name);
  // The image's base64 `data` decoded, the raw payload and the JSON text, byte for byte as written.
  EXPECT_EQ(readFile(img), w.images.at(5));
  EXPECT_EQ(readFile(raw), w.raws.at(7));
  EXPECT_EQ(readFile(log), w.logs.at(2));
}

INSTANTIATE_TEST_SUITE_P(All, McapWriterCompression,
                         ::testing::Values(Case{Compression::None, ""}, Case{Compression::Zstd, "zstd"},
                                           Case{Compression::Lz4, "lz4"}),
                         [](const auto& info) { return std::string(*info.param.name ? info.param.name : "none"); });

TEST_F(McapWriterTest, CompressionMakesTheFileSmaller) {
  std::map<std::string, std::uintmax_t> size;
  for (const Case& k :
       {Case{Compression::None, "none"}, Case{Compression::Zstd, "zstd"}, Case{Compression::Lz4, "lz4"}}) {
    writeLog(file(std::string(k.name) + ".mcap"), k.compression, 64 * 1024);
    size[k.name] = fs::file_size(file(std::string(k.name) + ".mcap"));
  }
  EXPECT_LT(size["zstd"], size["none"]);
  EXPECT_LT(size["lz4"], size["none"]);
}

TEST_F(McapWriterTest, TheCheckerReportsAMessageThatBreaksItsSchema) {
  const std::string path = file("bad.mcap");
  const Written w = writeLog(path, Compression::Zstd, 16 * 1024, 100, /*bad_log=*/3);
  const Checked c = check(path);
  ASSERT_FALSE(c.out.is_discarded()) << c.text;
  EXPECT_EQ(c.exit_code, 1) << c.text;
  EXPECT_FALSE(c.out["ok"].get<bool>());
  EXPECT_EQ((*channel(c.out, "/log"))["invalid"], 1) << c.text;
  EXPECT_EQ((*channel(c.out, "/tf"))["invalid"], 0);
  ASSERT_EQ(c.out["errors"].size(), 1u) << c.text;
  EXPECT_NE(c.out["errors"][0].get<std::string>().find("/log[3]"), std::string::npos) << c.text;
  // The rest of the file is still sound.
  EXPECT_TRUE(c.out["statistics_match"].get<bool>());
  EXPECT_EQ(c.out["message_count"].get<std::uint64_t>(), w.messages);
}

TEST_F(McapWriterTest, AFileWithoutMessagesIsValid) {
  const std::string path = file("empty.mcap");
  {
    sag::mcap::Writer w(path, {});
    w.addChannel(0, "/nothing", "json");
  }  // the destructor closes it
  const Checked c = check(path);
  ASSERT_FALSE(c.out.is_discarded()) << c.text;
  EXPECT_EQ(c.exit_code, 0) << c.text;
  EXPECT_EQ(c.out["chunks"], 0);
  EXPECT_EQ(c.out["message_count"], 0);
  EXPECT_TRUE(c.out["statistics_match"].get<bool>());
}

TEST_F(McapWriterTest, TheCheckerRejectsItsUsageAndADamagedFile) {
  EXPECT_EQ(check(file("missing.mcap"), {"--bogus"}).exit_code, 2);
  const std::string path = file("damaged.mcap");
  writeLog(path, Compression::Lz4, 16 * 1024, 50);
  std::string bytes = readFile(path);
  bytes[bytes.size() / 2] ^= 0x5A;  // inside a chunk: its CRC no longer matches
  std::ofstream(path, std::ios::binary) << bytes;
  const Checked c = check(path);
  EXPECT_EQ(c.exit_code, 1) << c.text;
  EXPECT_FALSE(c.out["ok"].get<bool>());
}

TEST_F(McapWriterTest, AnUnwritablePathIsNamedInTheError) {
  const std::string path = "/proc/x/y.mcap";
  try {
    sag::mcap::Writer w(path, {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST_F(McapWriterTest, AFailedWriteIsNamedInTheError) {
  sag::mcap::Writer w("/dev/full", {});  // opens, but every write fails (ENOSPC), seen once stdio flushes
  const std::uint16_t ch = w.addChannel(0, "/t", "application/octet-stream");
  const std::string payload(4096, 'x');
  try {
    for (int i = 0; i < 1000; ++i) w.write(ch, i, i, i, payload.data(), payload.size());
    w.close();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.write(ch, 0, 0, 0, "x", 1), std::logic_error);  // a failed writer is closed
}

TEST_F(McapWriterTest, MisuseIsRejected) {
  sag::mcap::Writer w(file("misuse.mcap"), {});
  EXPECT_THROW(w.addChannel(1, "/t", "json"), std::invalid_argument);  // no schema 1 yet
  EXPECT_THROW(w.addSchema("s", "", "data"), std::invalid_argument);   // no encoding: the data must be empty
  const std::uint16_t ch = w.addChannel(0, "/t", "json");
  EXPECT_THROW(w.write(ch + 1, 0, 0, 0, "{}", 2), std::invalid_argument);
  w.close();
  EXPECT_THROW(w.write(ch, 0, 0, 0, "{}", 2), std::logic_error);
}

}  // namespace
