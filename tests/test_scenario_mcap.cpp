// run.mcap of real runs, read back with the reference reader (@mcap/core, tests/mcap/check_mcap.mjs): valid and
// indexed, every channel with its schema and every JSON message valid against it, the message counts those of the
// run (the 1 kHz ticks decimated at record.mcap.*, the frames the robot received, events.jsonl's lines), and
// camera frames decoded from the file equal to the frames the robot received (PNG: pixel for pixel; JPEG: within
// its error). The same run twice gives the same file; a campaign keeps the failures' files only.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/run_mcap.h"
#include "sim/rendered_camera.h"
#include "support/mcap_check.h"
#include "support/pipeline.h"
#include "support/scratch.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace sag::test {
namespace {

json runWithMcap(const std::string& scenario, const std::vector<std::string>& sets, const std::string& out) {
  const auto s = test::loadTestScenario(scenario, sets);
  app::RunOptions o;
  o.out_dir = out;
  o.video = false;
  o.plots = false;
  o.progress = false;
  fs::remove_all(out);
  return app::runScenario(s, o).summary;
}

long lines(const fs::path& p) {
  std::ifstream in(p);
  long n = 0;
  for (std::string l; std::getline(in, l);) n += !l.empty();
  return n;
}

const json& channel(const json& report, const std::string& topic) {
  for (const json& c : report["channels"]) {
    if (c["topic"] == topic) return c;
  }
  static const json none = {{"count", -1}};
  ADD_FAILURE() << "no channel " << topic << " in " << report.dump();
  return none;
}

TEST(RunMcap, ARunsFileReadsBackWithTheReferenceReaderAndCountsTheRun) {
  const std::string out = scratchPath("visual-servo");
  const json j = runWithMcap("visual-servo", {"scenario.duration_s=1.5"}, out);
  ASSERT_EQ(j["mcap"]["file"], "run.mcap") << j["mcap"].dump();
  const std::string grf = scratchPath("grf-last.json");
  const json r = checkMcap(out + "/run.mcap", {"/grf:149:" + grf});
  ASSERT_TRUE(r["ok"].get<bool>()) << r.dump(2);
  EXPECT_TRUE(r["statistics_match"].get<bool>());
  // Standing (visual-servo trots not), the trunk controller's desired base force carries the robot's weight, and the
  // QP's forces sum to the wrench's force part (A's top rows are identities, eq. 3).
  const json g = json::parse(std::ifstream(grf));
  const app::Simulation sim(test::loadTestScenario("visual-servo", {}));
  const double mass = sim.world().model()->body_subtreemass[sim.world().robotIds().base_body];
  EXPECT_NEAR(g["trunk_wrench"]["desired"]["force"]["z"].get<double>(), mass * 9.81, 0.05 * mass * 9.81) << g.dump();
  double fz = 0;
  for (const json& leg : g["legs"]) fz += leg["qp"]["z"].get<double>();
  EXPECT_NEAR(g["trunk_wrench"]["qp"]["force"]["z"].get<double>(), fz, 1e-6 * mass * 9.81) << g.dump();
  EXPECT_GE(r["chunks"].get<int>(), 2);  // 1 MiB chunks: a second and a half of frames fills several
  for (const json& c : r["channels"]) {
    EXPECT_GT(c["schema"].get<std::string>().size(), 0u) << c["topic"];
    EXPECT_EQ(c["schema_encoding"], "jsonschema") << c["topic"];
    EXPECT_EQ(c["invalid"], 0) << c["topic"];
    EXPECT_TRUE(c["monotonic"].get<bool>()) << c["topic"];
    EXPECT_EQ(c["count"], j["mcap"]["messages"][c["topic"].get<std::string>()]) << c["topic"];
  }
  // The ticks the loop ran (each at 1 ms), decimated: state at 100 Hz, /tf at 50 Hz, /scene at 10 Hz (+ the static
  // world once); log.csv is written at 100 Hz from the same ticks.
  const long ticks = std::lround(j["sim_time_s"].get<double>() * 1000);
  EXPECT_EQ(ticks, 1500);
  EXPECT_EQ(channel(r, "/joint_states")["count"], (ticks + 9) / 10);
  EXPECT_EQ(channel(r, "/joint_states")["count"], lines(out + "/log.csv") - 1);
  for (const char* t : {"/grf", "/features", "/base_command", "/phase", "/supervisor"}) {
    EXPECT_EQ(channel(r, t)["count"], (ticks + 9) / 10) << t;
  }
  EXPECT_EQ(channel(r, "/tf")["count"], (ticks + 19) / 20);
  EXPECT_EQ(channel(r, "/scene")["count"], (ticks + 99) / 100 + 1);
  // Every frame the robot received (30 Hz, after its latency), and a detection per processed frame.
  const long delivered = j["camera_frames"]["delivered"].get<long>();
  EXPECT_GE(delivered, 40);
  EXPECT_EQ(channel(r, "/camera/color")["count"], delivered);
  EXPECT_EQ(channel(r, "/camera/depth")["count"], (delivered + 5) / 6);  // record.mcap.depth_every: 6
  EXPECT_EQ(channel(r, "/camera/calibration")["count"], delivered);
  EXPECT_EQ(channel(r, "/camera/detection")["count"], j["camera_frames"]["processed"]);
  EXPECT_EQ(channel(r, "/events")["count"], lines(out + "/events.jsonl"));
}

// The k-th frames the robot received, kept here while the same simulation records them.
struct Kept {
  std::map<long, sim::RgbdFrame> frames;
};

Kept recordFrames(const std::string& fmt, const std::string& path, const std::vector<long>& keep, double seconds) {
  const auto s = test::loadTestScenario("visual-servo", {"record.mcap.color_format=" + fmt, "record.mcap.depth_every=1"});
  app::Simulation sim(s);
  sim::RenderedCamera camera(sim.world().model(), sim.world().robotIds().camera, s.sim.camera_width,
                             s.sim.camera_height, 1, s.sim.camera_sensor, s.sim.camera_textures);
  sim.setFrameSource(&camera);
  sim.keepFrames(true, true);
  Kept kept;
  {
    app::RunMcap mcap(s, sim.world().model(), path);
    long n = 0;
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
      sim.step();
      mcap.onTick(sim);
      if (sim.frameDelivered() && std::find(keep.begin(), keep.end(), n++) != keep.end()) {
        kept.frames[n - 1] = sim.lastFrame();
      }
    }
    EXPECT_TRUE(mcap.close()) << mcap.error();
  }
  return kept;
}

cv::Mat decoded(const std::string& file, int flags) {
  const cv::Mat m = cv::imread(file, flags);
  EXPECT_FALSE(m.empty()) << file;
  return m;
}

TEST(RunMcap, CameraFramesInTheFileAreTheFramesTheRobotReceived) {
  const std::vector<long> keep = {0, 7, 19};
  for (const std::string fmt : {"png", "jpeg"}) {
    const std::string path = scratchPath("frames-" + fmt + ".mcap");
    const Kept kept = recordFrames(fmt, path, keep, 1.0);
    ASSERT_EQ(kept.frames.size(), keep.size());
    std::vector<std::string> dumps;
    for (long k : keep) {
      dumps.push_back("/camera/color:" + std::to_string(k) + ":" + scratchPath(fmt + std::to_string(k) + ".img"));
      dumps.push_back("/camera/depth:" + std::to_string(k) + ":" + scratchPath(fmt + std::to_string(k) + ".depth"));
    }
    const json r = checkMcap(path, dumps);
    ASSERT_TRUE(r["ok"].get<bool>()) << r.dump(2);
    for (long k : keep) {
      const sim::RgbdFrame& f = kept.frames.at(k);
      const cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.rgb.data()));
      cv::Mat bgr = decoded(scratchPath(fmt + std::to_string(k) + ".img"), cv::IMREAD_COLOR), got;
      cv::cvtColor(bgr, got, cv::COLOR_BGR2RGB);
      ASSERT_EQ(got.size(), rgb.size());
      if (fmt == "png") {
        EXPECT_EQ(cv::norm(got, rgb, cv::NORM_INF), 0) << "frame " << k;
      } else {  // JPEG at quality 90: a PSNR above 30 dB (typical for q90 is 35-40 dB)
        EXPECT_GT(cv::PSNR(got, rgb), 30.0) << "frame " << k;
      }
      // Depth: the 16-bit PNG in mm is the frame's depth rounded to the millimetre, every pixel (0: invalid).
      const cv::Mat mm = decoded(scratchPath(fmt + std::to_string(k) + ".depth"), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(mm.type(), CV_16UC1);
      long wrong = 0, valid = 0;
      for (int i = 0; i < f.width * f.height; ++i) {
        const double z = f.depth_m[i];
        const int want = std::isfinite(z) && z > 0 && z < 65.5355 ? static_cast<int>(std::lround(z * 1000)) : 0;
        wrong += mm.at<uint16_t>(i / f.width, i % f.width) != want;
        valid += want > 0;
      }
      EXPECT_EQ(wrong, 0) << "frame " << k;
      EXPECT_GT(valid, f.width * f.height / 2) << "frame " << k;  // the floor and the bottle fill the view
    }
  }
}

std::string fileBytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RunMcap, TheSameRunGivesTheSameFileAndNoMcapGivesNone) {
  const std::vector<std::string> sets = {"scenario.duration_s=0.6"};
  const json a = runWithMcap("visual-servo", sets, scratchPath("a"));
  const json b = runWithMcap("visual-servo", sets, scratchPath("b"));
  const std::string fa = fileBytes(scratchPath("a") + "/run.mcap"), fb = fileBytes(scratchPath("b") + "/run.mcap");
  EXPECT_GT(fa.size(), 100000u);
  EXPECT_TRUE(fa == fb) << "run.mcap differs between two runs of the same scenario and seed";
  const json c = runWithMcap("visual-servo", {"scenario.duration_s=0.2", "record.mcap.enabled=false"}, scratchPath("c"));
  EXPECT_EQ(c["mcap"]["file"], "disabled");
  EXPECT_FALSE(fs::exists(scratchPath("c") + "/run.mcap"));
}

// A run.mcap that cannot be written (here a folder of that name) is a warning and a note in summary.json; the
// run and its result are as without it.
TEST(RunMcap, AFileThatCannotBeWrittenLeavesTheRunAsItWas) {
  const std::string out = scratchPath("unwritable");
  fs::remove_all(out);
  fs::create_directories(out + "/run.mcap");
  const auto s = test::loadTestScenario("stand", {"scenario.duration_s=0.3", "camera.enabled=false"});
  app::RunOptions o;
  o.out_dir = out;
  o.video = false;
  o.plots = false;
  o.progress = false;
  const app::RunResult r = app::runScenario(s, o);
  const std::string file = r.summary["mcap"]["file"];
  EXPECT_EQ(file.rfind("failed: ", 0), 0u) << file;
  EXPECT_NE(file.find("run.mcap"), std::string::npos) << file;
  EXPECT_TRUE(r.success) << r.summary.dump();
}

}  // namespace
}  // namespace sag::test
