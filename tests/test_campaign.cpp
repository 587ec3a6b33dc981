// Campaigns (src/app/campaign.h): the statistics against known values, the --randomize and --shard parsing and
// their errors, the per-trial seeds and draws; then the CLI for real on short `stand` trials (camera off,
// 0.5 s, about a second each): a 4-trial campaign on 2 jobs, a trial rerun from its recorded command, two
// sequential shards merged into the same table, bad input (exit 2, the argument named) and trials that crash,
// die without a summary or fall (recorded as failures with their reasons while the campaign completes);
// --compare with a fake trial executable: the same trials per configuration, each configuration's block equal to
// the campaign run alone with --set KEY=V, the paired comparison, bad --compare input, shards merged.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "app/campaign.h"
#include "app/scenario.h"
#include "support/input_error.h"

namespace fs = std::filesystem;
using sag::app::CampaignOptions;
using sag::app::RandomizeSpec;
using sag::test::inputErrorOf;

namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout + stderr
};

Result shell(const std::string& cmd) {
  Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Result sagCli(const std::string& args) { return shell(std::string(SAG_BINARY) + " " + args); }

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / "sag_test_campaign" / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return nlohmann::json::parse(in);
}

// Short trials: stand, camera off, 0.5 s simulated.
const std::string kTrial =
    "stand --duration 0.5 --set camera.enabled=false --randomize 'robot.base_position[2]=0.48:0.52' "
    "--randomize 'objects.stool_position[1]=-0.4:-0.2'";

}  // namespace

TEST(CampaignStats, WilsonIntervalMatchesKnownValues) {
  // 8/10: [0.4902, 0.9433] (Wilson 1927; e.g. statsmodels proportion_confint(8, 10, method="wilson")).
  auto ci = sag::app::wilsonInterval(8, 10);
  EXPECT_NEAR(ci.lo, 0.4902, 5e-4);
  EXPECT_NEAR(ci.hi, 0.9433, 5e-4);
  ci = sag::app::wilsonInterval(10, 10);  // all succeed: the upper end is 1, the lower 0.7225
  EXPECT_NEAR(ci.lo, 0.7225, 5e-4);
  EXPECT_DOUBLE_EQ(ci.hi, 1.0);
  ci = sag::app::wilsonInterval(0, 20);
  EXPECT_DOUBLE_EQ(ci.lo, 0.0);
  EXPECT_NEAR(ci.hi, 0.1611, 5e-4);
  ci = sag::app::wilsonInterval(45, 50);
  EXPECT_NEAR(ci.lo, 0.7864, 5e-4);
  EXPECT_NEAR(ci.hi, 0.9565, 5e-4);
  ci = sag::app::wilsonInterval(0, 0);  // nothing known
  EXPECT_DOUBLE_EQ(ci.lo, 0.0);
  EXPECT_DOUBLE_EQ(ci.hi, 1.0);
}

TEST(CampaignStats, PercentileInterpolatesLikeNumpy) {
  using sag::app::percentile;
  std::vector<double> v;
  for (int i = 20; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  EXPECT_DOUBLE_EQ(percentile(v, 0.5), 10.5);
  EXPECT_DOUBLE_EQ(percentile(v, 0.95), 19.05);  // numpy.percentile(range(1, 21), 95)
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 1.0), 20.0);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(percentile({7}, 0.95), 7.0);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
}

TEST(CampaignStats, StatisticsOfTrialRecords) {
  nlohmann::ordered_json trials = nlohmann::ordered_json::array();
  for (int i = 0; i < 10; ++i) {
    trials.push_back({{"index", i},
                      {"success", i < 8},
                      {"failure", i < 8 ? "" : (i == 8 ? "crashed: signal 11 (Segmentation fault)" : "fell")},
                      {"wall_time_s", 1.5},
                      {"metrics", i == 9 ? nlohmann::ordered_json::object()
                                         : nlohmann::ordered_json{{"x", static_cast<double>(i)}}}});
  }
  const auto s = sag::app::campaignStatistics(trials);
  EXPECT_EQ(s["completed_trials"].get<int>(), 10);
  EXPECT_EQ(s["successes"].get<int>(), 8);
  EXPECT_DOUBLE_EQ(s["success_rate"].get<double>(), 0.8);
  EXPECT_NEAR(s["success_rate_ci95"][0].get<double>(), 0.490, 1e-3);
  EXPECT_NEAR(s["success_rate_ci95"][1].get<double>(), 0.943, 1e-3);
  EXPECT_EQ(s["metrics"]["x"]["n"].get<int>(), 9);  // trial 9 has no x
  EXPECT_DOUBLE_EQ(s["metrics"]["x"]["mean"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(s["metrics"]["x"]["p50"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(s["metrics"]["x"]["p95"].get<double>(), 7.6);
  EXPECT_EQ(s["failure_reasons"].size(), 2u);
  EXPECT_EQ(s["failure_reasons"]["fell"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(s["trial_wall_time_sum_s"].get<double>(), 15.0);
}

TEST(CampaignArgs, RandomizeParsesScalarsAndListElements) {
  RandomizeSpec s = sag::app::parseRandomize("objects.bottle_position[1]=-0.4:-0.2");
  EXPECT_EQ(s.key, "objects.bottle_position");
  EXPECT_EQ(s.index, 1);
  EXPECT_DOUBLE_EQ(s.lo, -0.4);
  EXPECT_DOUBLE_EQ(s.hi, -0.2);
  EXPECT_EQ(s.name(), "objects.bottle_position[1]");
  s = sag::app::parseRandomize("camera.depth_noise_scale=0:2.5e0");
  EXPECT_EQ(s.key, "camera.depth_noise_scale");
  EXPECT_EQ(s.index, -1);
  EXPECT_DOUBLE_EQ(s.hi, 2.5);
}

TEST(CampaignArgs, RandomizeErrorsNameTheArgument) {
  using sag::app::parseRandomize;
  auto err = [](const std::string& a) { return inputErrorOf([&] { (void)parseRandomize(a); }); };
  EXPECT_NE(err("camera.drop_probability").find("--randomize camera.drop_probability: expected KEY=LO:HI"),
            std::string::npos);
  EXPECT_NE(err("x=0.3:0.1").find("empty or inverted range"), std::string::npos);
  EXPECT_NE(err("x=0.3:0.3").find("empty or inverted range"), std::string::npos);
  EXPECT_NE(err("x=a:1").find("LO: expected a finite number, got 'a'"), std::string::npos);
  EXPECT_NE(err("x=0:1:2").find("expected a range LO:HI"), std::string::npos);
  EXPECT_NE(err("x=0:inf").find("HI: expected a finite number"), std::string::npos);
  EXPECT_NE(err("x[-1]=0:1").find("expected KEY[i] with i an integer >= 0"), std::string::npos);
  EXPECT_NE(err("x[1=0:1").find("expected KEY[i]"), std::string::npos);

  const auto cfg = sag::app::loadScenario("stand", {}).config;
  auto check = [&](const std::string& a) {
    return inputErrorOf([&] {
      RandomizeSpec s = parseRandomize(a);
      sag::app::checkRandomize(s, cfg);
    });
  };
  EXPECT_EQ(check("objects.bottle_position[2]=0.5:0.7"), "");
  EXPECT_NE(check("objects.botle_position[1]=0:1").find("unknown key 'objects.botle_position'"), std::string::npos);
  EXPECT_NE(check("objects.bottle_position[3]=0:1").find("index 3 out of range: 'objects.bottle_position' has 3"),
            std::string::npos);
  EXPECT_NE(check("objects.bottle_position=0:1").find("randomise one element as objects.bottle_position[i]"),
            std::string::npos);
  EXPECT_NE(check("camera.enabled=0:1").find("'camera.enabled' is not a number"), std::string::npos);
  EXPECT_NE(check("camera.drop_probability[0]=0:1").find("not a list of numbers"), std::string::npos);
  EXPECT_NE(check("throws.count=0.2:0.8").find("is an integer and no integer lies in"), std::string::npos);
  RandomizeSpec n = parseRandomize("throws.count=0:3");
  sag::app::checkRandomize(n, cfg);
  EXPECT_TRUE(n.integer);
}

TEST(CampaignArgs, ShardParsing) {
  const auto s = sag::app::parseShard("1/4");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 4);
  auto err = [](const std::string& a) { return inputErrorOf([&] { (void)sag::app::parseShard(a); }); };
  EXPECT_NE(err("0/0").find("--shard 0/0: expected K >= 1"), std::string::npos);
  EXPECT_NE(err("2/2").find("--shard 2/2: expected I in 0..1"), std::string::npos);
  EXPECT_NE(err("-1/2").find("--shard -1/2"), std::string::npos);
  EXPECT_NE(err("1").find("expected I/K"), std::string::npos);
}

TEST(CampaignPlan, SeedsDrawsAndSetsPerTrial) {
  CampaignOptions o;
  o.scenario = "stand";
  o.trials = 6;
  o.seed = 40;
  o.out_dir = "unused";
  o.sets = {"camera.enabled=false"};
  o.randomize = {"objects.bottle_position[1]=-0.4:-0.2", "objects.bottle_position[0]=1.0:2.0",
                 "camera.depth_noise_scale=0:2", "throws.count=1:3"};
  const auto plan = sag::app::planCampaign(o);
  ASSERT_EQ(plan.all.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const auto& t = plan.all[i];
    EXPECT_EQ(t.seed, 40 + i);
    EXPECT_EQ(t.dir, "trial-000" + std::to_string(i));
    ASSERT_EQ(t.values.size(), 4u);
    EXPECT_GE(t.values[0], -0.4);
    EXPECT_LE(t.values[0], -0.2);
    EXPECT_GE(t.values[1], 1.0);
    EXPECT_LE(t.values[1], 2.0);
    EXPECT_GE(t.values[2], 0.0);
    EXPECT_LE(t.values[2], 2.0);
    EXPECT_EQ(t.values[3], std::round(t.values[3]));  // integer key: integers in [1, 3]
    EXPECT_GE(t.values[3], 1.0);
    EXPECT_LE(t.values[3], 3.0);
    // The campaign's --set first, then one --set per key: both list elements in one list, the third kept.
    ASSERT_EQ(t.sets.size(), 4u);
    EXPECT_EQ(t.sets[0], "camera.enabled=false");
    EXPECT_EQ(t.sets[1].rfind("objects.bottle_position=[", 0), 0u) << t.sets[1];
    EXPECT_NE(t.sets[1].find(",0.60]"), std::string::npos) << t.sets[1];
    // The values passed are exactly the values recorded, and the scenario accepts them.
    const auto s = sag::app::loadScenario("stand", t.sets);
    EXPECT_DOUBLE_EQ(s.sim.bottle_position.y(), t.values[0]);
    EXPECT_DOUBLE_EQ(s.sim.bottle_position.x(), t.values[1]);
    EXPECT_DOUBLE_EQ(s.sim.camera_sensor.noise_scale, t.values[2]);
    EXPECT_DOUBLE_EQ(s.sim.bottle_position.z(), 0.60);
  }
  EXPECT_NE(plan.all[0].values[0], plan.all[1].values[0]);
  // A trial's draws depend on (S, i) only: not on N, nor on the shard.
  o.trials = 3;
  o.shard = "1/2";
  const auto plan3 = sag::app::planCampaign(o);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(plan3.all[i].values, plan.all[i].values);
  EXPECT_EQ(sag::app::drawTrial(plan.randomize, 40, 5), plan.all[5].values);
  EXPECT_NE(sag::app::drawTrial(plan.randomize, 41, 4), plan.all[5].values);  // seed 41 + 4 is not trial 5
  // The campaign id: what decides the trials, not the shard.
  EXPECT_NE(plan3.id, plan.id);  // N differs
  o.trials = 6;
  EXPECT_EQ(sag::app::planCampaign(o).id, plan.id);
  o.seed = 41;
  EXPECT_NE(sag::app::planCampaign(o).id, plan.id);
}

TEST(CampaignPlan, BadInputNamesTheArgument) {
  CampaignOptions o;
  o.scenario = "stand";
  o.trials = 2;
  o.out_dir = "unused";
  auto err = [&] { return inputErrorOf([&] { (void)sag::app::planCampaign(o); }); };
  o.trials = 0;
  EXPECT_NE(err().find("--trials: expected an integer >= 1"), std::string::npos);
  o.trials = 2;
  o.randomize = {"camera.drop_probability=0.5:1.5"};  // outside the key's own range
  EXPECT_NE(err().find("the scenario rejects camera.drop_probability = 1.5"), std::string::npos) << err();
  o.randomize = {"scenario.duration_s=-1:1"};
  EXPECT_NE(err().find("the scenario rejects scenario.duration_s = -1"), std::string::npos) << err();
  o.randomize = {"camera.rate_hz=10:20", "camera.rate_hz=20:30"};
  EXPECT_NE(err().find("'camera.rate_hz' is randomised twice"), std::string::npos) << err();
  o.randomize = {};
  o.sets = {"camera.nosuch=1"};
  EXPECT_NE(err().find("--set camera.nosuch=1: unknown key"), std::string::npos) << err();
  o.sets = {};
  o.seed = 2147483647;
  EXPECT_NE(err().find("--seed"), std::string::npos) << err();
}

TEST(CampaignPlan, RerunCommandIsQuotedForTheShell) {
  sag::app::TrialPlan t;
  t.seed = 7;
  t.sets = {"camera.enabled=false", "objects.bottle_position=[1.6,-0.3,0.6]", "scenario.description=it's"};
  EXPECT_EQ(sag::app::rerunCommand("/b/sag", "stand", t),
            "/b/sag run stand --seed 7 --set camera.enabled=false --set 'objects.bottle_position=[1.6,-0.3,0.6]' "
            "--set 'scenario.description=it'\\''s'");
}

// The whole path: 4 trials on 2 jobs, a rerun of trial 2, the same campaign as two sequential shards, merged.
TEST(CampaignCli, FourTrialsRerunAndShardsMerged) {
  const fs::path out = tempDir("four");
  Result r = sagCli("campaign " + kTrial + " --trials 4 --jobs 2 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto c = readJson(out / "campaign.json");
  EXPECT_TRUE(fs::exists(out / "campaign.md"));
  EXPECT_EQ(c["n_trials"].get<int>(), 4);
  EXPECT_EQ(c["jobs"].get<int>(), 2);
  ASSERT_EQ(c["trials"].size(), 4u);
  EXPECT_EQ(c["seeds"], nlohmann::json({0, 1, 2, 3}));
  EXPECT_EQ(c["successes"].get<int>(), 4) << c.dump(1);
  EXPECT_DOUBLE_EQ(c["success_rate"].get<double>(), 1.0);
  EXPECT_NEAR(c["success_rate_ci95"][0].get<double>(), 0.510, 1e-3);
  EXPECT_TRUE(c["failure_reasons"].empty());
  double wall_sum = 0, height_sum = 0;
  for (int i = 0; i < 4; ++i) {
    const auto& t = c["trials"][i];
    EXPECT_EQ(t["index"].get<int>(), i);
    EXPECT_EQ(t["seed"].get<int>(), i);
    EXPECT_EQ(t["exit_code"].get<int>(), 0);
    const double z = t["values"]["robot.base_position[2]"].get<double>();
    EXPECT_GE(z, 0.48);
    EXPECT_LE(z, 0.52);
    EXPECT_TRUE(fs::exists(out / t["dir"].get<std::string>() / "summary.json"));
    EXPECT_EQ(readJson(out / t["dir"].get<std::string>() / "summary.json")["seed"].get<int>(), i);
    EXPECT_EQ(readJson(out / t["dir"].get<std::string>() / "summary.json")["plots"], nlohmann::json::array());
    EXPECT_FALSE(fs::exists(out / t["dir"].get<std::string>() / "base_track.png"));  // trials: --no-plots
    wall_sum += t["wall_time_s"].get<double>();
    height_sum += t["metrics"]["final_base_height_m"].get<double>();
  }
  EXPECT_NEAR(c["trial_wall_time_sum_s"].get<double>(), wall_sum, 1e-9);
  EXPECT_NEAR(c["metrics"]["final_base_height_m"]["mean"].get<double>(), height_sum / 4, 1e-12);
  EXPECT_EQ(c["metrics"]["final_base_height_m"]["n"].get<int>(), 4);
  const double eff = c["parallel_efficiency"].get<double>();
  EXPECT_NEAR(eff, wall_sum / (2 * c["total_wall_time_s"].get<double>()), 1e-9);
  EXPECT_GT(eff, 0.3);  // both jobs ran side by side (a loose bound: the machine is shared)
  EXPECT_LE(eff, 1.05);

  // The rerun command reproduces trial 2's metrics exactly.
  const auto& t2 = c["trials"][2];
  const fs::path again = tempDir("four_rerun2");
  r = shell(t2["rerun"].get<std::string>() + " --no-video --out " + again.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readJson(again / "summary.json")["metrics"], readJson(out / "trial-0002" / "summary.json")["metrics"]);

  // The same campaign as two shards, one job each (sequential trials), merged: the same table.
  const fs::path s0 = tempDir("four_s0"), s1 = tempDir("four_s1"), merged = tempDir("four_merged");
  for (const auto& [shard, dir] : {std::pair{"0/2", s0}, std::pair{"1/2", s1}}) {
    r = sagCli("campaign " + kTrial + " --trials 4 --jobs 1 --shard " + shard + " --out " + dir.string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto j0 = readJson(s0 / "campaign.json");
  EXPECT_EQ(j0["shard"]["index"].get<int>(), 0);
  EXPECT_EQ(j0["shard"]["count"].get<int>(), 2);
  EXPECT_EQ(j0["campaign_id"], c["campaign_id"]);
  EXPECT_EQ(j0["seeds"], nlohmann::json({0, 2}));
  r = sagCli("campaign-merge " + s1.string() + " " + s0.string() + " --out " + merged.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto m = readJson(merged / "campaign.json");
  EXPECT_TRUE(fs::exists(merged / "campaign.md"));
  EXPECT_EQ(m["successes"], c["successes"]);
  EXPECT_EQ(m["completed_trials"].get<int>(), 4);
  EXPECT_EQ(m["success_rate_ci95"], c["success_rate_ci95"]);
  EXPECT_EQ(m["failure_reasons"], c["failure_reasons"]);
  ASSERT_EQ(m["metrics"].size(), c["metrics"].size());
  for (const auto& [k, v] : c["metrics"].items()) {
    EXPECT_EQ(m["metrics"][k]["mean"], v["mean"]) << k;
    EXPECT_EQ(m["metrics"][k]["p95"], v["p95"]) << k;
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(m["trials"][i]["index"].get<int>(), i);
    EXPECT_EQ(m["trials"][i]["values"], c["trials"][i]["values"]);
    EXPECT_EQ(m["trials"][i]["metrics"], c["trials"][i]["metrics"]);
    EXPECT_TRUE(fs::exists(merged / m["trials"][i]["dir"].get<std::string>() / "summary.json"));
  }

  // Merge errors: a missing shard, a duplicate, a shard of another campaign; each names the folder.
  r = sagCli("campaign-merge " + s0.string() + " --out " + tempDir("bad_merge").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing: shard 1/2"), std::string::npos) << r.output;
  r = sagCli("campaign-merge " + s0.string() + " " + s1.string() + " " + s0.string() + " --out " +
          tempDir("bad_merge").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(s0.string() + ": shard 0/2 given twice"), std::string::npos) << r.output;
  const fs::path other = tempDir("four_other");
  fs::create_directories(other);
  auto o1 = readJson(s1 / "campaign.json");
  o1["campaign_id"] = "0123456789abcdef";
  std::ofstream(other / "campaign.json") << o1.dump();
  r = sagCli("campaign-merge " + s0.string() + " " + other.string() + " --out " + tempDir("bad_merge").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(other.string() + ": a shard of another campaign"), std::string::npos) << r.output;
  r = sagCli("campaign-merge " + merged.string() + " --out " + tempDir("bad_merge").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("a merged campaign, not a shard"), std::string::npos) << r.output;
  r = sagCli("campaign-merge " + tempDir("nothing_here").string() + " --out " + tempDir("bad_merge").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("no campaign.json"), std::string::npos) << r.output;
}

TEST(CampaignCli, BadInputIsExitCode2AndRunsNothing) {
  const fs::path out = tempDir("bad");
  const std::pair<const char*, const char*> cases[] = {
      {"--trials 2 --randomize nosuch.key=0:1", "unknown key 'nosuch.key'"},
      {"--trials 2 --randomize objects.bottle_position[1]=0.2:0.1", "empty or inverted range"},
      {"--trials 2 --randomize objects.bottle_position[5]=0:1", "index 5 out of range"},
      {"--trials 2 --randomize camera.drop_probability=0.5:2", "the scenario rejects camera.drop_probability = 2"},
      {"--trials 0", "--trials: expected an integer >= 1"},
      {"--trials 2 --jobs 0", "--jobs: expected an integer >= 1"},
      {"--trials 2 --shard 0/0", "--shard 0/0: expected K >= 1"},
      {"--trials 2 --shard 3/2", "--shard 3/2: expected I in 0..1"},
      {"--trials 2 --set camera.nosuch=1", "unknown key 'camera.nosuch'"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = sagCli(std::string("campaign stand ") + args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out / "trial-0000")) << args;
  }
  EXPECT_EQ(sagCli("campaign stand --out " + out.string()).code, 2);  // --trials is required
  EXPECT_EQ(sagCli("campaign-merge --out " + out.string()).code, 2);  // no folders
}

// Trials that crash (SIGSEGV), exit without a summary, or fall: failures with their reasons, the campaign goes on.
// SAG_CAMPAIGN_EXE points at a wrapper that misbehaves for some seeds and runs sag for the others.
TEST(CampaignCli, CrashingAndFailingTrialsAreRecorded) {
  const fs::path dir = tempDir("crash");
  fs::create_directories(dir);
  const fs::path wrapper = dir / "wrapper.sh";
  std::ofstream(wrapper) << "#!/bin/sh\n"
                            "seed=''; prev=''\n"
                            "for a in \"$@\"; do [ \"$prev\" = --seed ] && seed=$a; prev=$a; done\n"
                            "case $seed in\n"
                            "  1) kill -SEGV $$ ;;\n"
                            "  2) echo 'dying without a summary' >&2; exit 3 ;;\n"
                            "  3) exec " SAG_BINARY " \"$@\" --set fall.min_base_height_m=0.6 ;;\n"
                            "  *) exec " SAG_BINARY " \"$@\" ;;\n"
                            "esac\n";
  fs::permissions(wrapper, fs::perms::owner_all);
  const fs::path out = dir / "out";
  const Result r = shell("SAG_CAMPAIGN_EXE=" + wrapper.string() + " " + SAG_BINARY +
                         " campaign stand --duration 0.5 --set camera.enabled=false --trials 5 --jobs 2 --out " +
                         out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto c = readJson(out / "campaign.json");
  ASSERT_EQ(c["trials"].size(), 5u);
  EXPECT_EQ(c["successes"].get<int>(), 2);  // seeds 0 and 4
  const auto& t = c["trials"];
  EXPECT_TRUE(t[0]["success"].get<bool>());
  EXPECT_TRUE(t[4]["success"].get<bool>());
  EXPECT_FALSE(t[1]["success"].get<bool>());
  EXPECT_EQ(t[1]["signal"].get<int>(), 11);
  EXPECT_TRUE(t[1]["exit_code"].is_null());
  EXPECT_EQ(t[1]["failure"].get<std::string>().rfind("crashed: signal 11", 0), 0u) << t[1].dump();
  EXPECT_EQ(t[2]["exit_code"].get<int>(), 3);
  EXPECT_EQ(t[2]["failure"].get<std::string>(), "no summary.json (exit 3)");
  EXPECT_EQ(t[2]["log_tail"].get<std::string>(), "dying without a summary");
  EXPECT_EQ(t[3]["exit_code"].get<int>(), 1);
  EXPECT_EQ(t[3]["failure"].get<std::string>(), "trunk below fall.min_base_height_m") << t[3].dump();
  EXPECT_EQ(c["failure_reasons"].size(), 3u);
  for (const auto& [k, v] : c["failure_reasons"].items()) EXPECT_EQ(v.get<int>(), 1) << k;
  // Metrics of the trials that have a summary: the falling trial's too.
  EXPECT_EQ(c["metrics"]["drift_m"]["n"].get<int>(), 3);
  std::ifstream md(out / "campaign.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| no summary.json (exit 3) | 1 |"), std::string::npos) << text;
}

// --keep-mcap: failed (the default) removes the successes' run.mcap, all keeps every one, none records none.
TEST(CampaignCli, KeepMcapKeepsTheFailuresFilesOnly) {
  const fs::path dir = tempDir("keep-mcap");
  // Seed 7's draws: trial 0's fall height 0.39 m (it stands at 0.49 m: a success), trial 1's 0.53 m (a fall).
  const std::string trials = " campaign stand --duration 0.3 --set camera.enabled=false --trials 2 --jobs 2 "
                             "--randomize fall.min_base_height_m=0.3:0.7 --seed 7";
  std::map<std::string, std::array<bool, 2>> kept;
  for (const std::string keep : {"failed", "all", "none"}) {
    const fs::path out = dir / keep;
    const Result r = sagCli(trials + " --keep-mcap " + keep + " --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const auto c = readJson(out / "campaign.json");
    ASSERT_EQ(c["trials"].size(), 2u);
    for (int i = 0; i < 2; ++i) {
      const auto& t = c["trials"][i];
      kept[keep][i] = fs::exists(out / t["dir"].get<std::string>() / "run.mcap");
      EXPECT_EQ(t["mcap"], kept[keep][i] ? "run.mcap" : keep == "failed" ? "removed" : "none") << t.dump();
    }
    const bool s0 = c["trials"][0]["success"].get<bool>(), s1 = c["trials"][1]["success"].get<bool>();
    ASSERT_NE(s0, s1) << "the draws should give one success and one failure: " << c["trials"].dump();
    if (keep == "failed") {
      EXPECT_EQ(kept[keep][0], !s0);
      EXPECT_EQ(kept[keep][1], !s1);
    }
  }
  EXPECT_TRUE(kept["all"][0] && kept["all"][1]);
  EXPECT_FALSE(kept["none"][0] || kept["none"][1]);
  EXPECT_NE(sagCli(trials + " --keep-mcap some --out " + (dir / "bad").string()).code, 0);
}

// docs/campaigns.md's GNU parallel form, run for real where GNU parallel is installed.
TEST(CampaignCli, GnuParallelForm) {
  if (shell("command -v parallel").code != 0) GTEST_SKIP() << "GNU parallel is not installed (apt-get install parallel)";
  const fs::path dir = tempDir("parallel");
  fs::create_directories(dir);
  const std::string sag_bin = SAG_BINARY;
  Result r = shell("cd " + dir.string() + " && parallel --will-cite -j 2 " + sag_bin + " campaign " + kTrial +
                   " --trials 4 --jobs 1 --shard {}/2 --out shard-{} ::: 0 1 && " + sag_bin +
                   " campaign-merge shard-0 shard-1 --out merged");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto m = readJson(dir / "merged" / "campaign.json");
  EXPECT_EQ(m["completed_trials"].get<int>(), 4);
}

// scripts/slurm/campaign.sbatch as array tasks 0 and 1 of 2 would run it (the variables Slurm sets, no daemons:
// the Slurm daemons are tests/slurm_campaign.sh's), then merged: the same table as one local run.
TEST(CampaignCli, SlurmArrayScriptRunsOneShardPerTask) {
  const fs::path dir = tempDir("sbatch");
  const std::string script = std::string(SAG_SOURCE_ROOT) + "/scripts/slurm/campaign.sbatch";
  const std::string opts = "stand --trials 3 --duration 0.5 --set camera.enabled=false "
                           "--randomize 'robot.base_position[2]=0.48:0.52'";
  for (int task = 0; task < 2; ++task) {
    const Result r = shell("SAG=" SAG_BINARY " SLURM_ARRAY_TASK_ID=" + std::to_string(task) +
                           " SLURM_ARRAY_TASK_COUNT=2 bash " + script + " " + dir.string() + " " + opts);
    ASSERT_EQ(r.code, 0) << r.output;
  }
  EXPECT_EQ(readJson(dir / "shard-1" / "campaign.json")["seeds"], nlohmann::json({1}));
  Result r = sagCli("campaign-merge " + (dir / "shard-0").string() + " " + (dir / "shard-1").string() + " --out " +
                    (dir / "merged").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path local = tempDir("sbatch_local");
  r = sagCli("campaign " + opts + " --jobs 2 --out " + local.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto m = readJson(dir / "merged" / "campaign.json"), l = readJson(local / "campaign.json");
  EXPECT_EQ(m["campaign_id"], l["campaign_id"]);
  EXPECT_EQ(m["successes"], l["successes"]);
  EXPECT_EQ(m["metrics"], l["metrics"]);
  // Not an array task, or a task outside 0..K-1: exit 2 with the reason.
  r = shell("bash " + script + " " + dir.string() + " " + opts);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("not a job array task"), std::string::npos) << r.output;
  r = shell("SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2 bash " + script + " " + dir.string() + " " + opts);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("the array must be 0-1"), std::string::npos) << r.output;
}

// --compare, with a fake trial executable (SAG_CAMPAIGN_EXE; no simulation): it reads --out, --seed and the
// --set arm.mode=V it is given, writes a summary.json whose metrics depend on the seed and the mode (score =
// seed x 1 for hold, x 3 for velocity; `same` = 7 in both; `only_velocity` in velocity only) and succeeds for
// hold unless seed % 3 == 0, for velocity unless seed is odd. It keeps its arguments in args.txt and appends
// "seed mode" to $FAKE_ORDER, the order the trials were started in.
namespace {

fs::path writeFakeTrial(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path fake = dir / "fake_trial.sh";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "out=''; seed=''; mode=hold; prev=''\n"
                         "for a in \"$@\"; do\n"
                         "  [ \"$prev\" = --out ] && out=$a\n"
                         "  [ \"$prev\" = --seed ] && seed=$a\n"
                         "  case \"$prev=$a\" in --set=arm.mode=*) mode=${a#arm.mode=} ;; esac\n"
                         "  prev=$a\n"
                         "done\n"
                         "echo \"$@\" > \"$out/args.txt\"\n"
                         "[ -n \"$FAKE_ORDER\" ] && echo \"$seed $mode\" >> \"$FAKE_ORDER\"\n"
                         "if [ \"$mode\" = velocity ]; then k=3; ok=$(( seed % 2 == 0 )); extra=', \"only_velocity\": 1';\n"
                         "else k=1; ok=$(( seed % 3 != 0 )); extra=''; fi\n"
                         "if [ $ok = 1 ]; then s=true; fall=''; else s=false; fall=\"fake fall ($mode)\"; fi\n"
                         "printf '{\"success\": %s, \"seed\": %s, \"sim_time_s\": 0.5, \"fall_reason\": \"%s\", "
                         "\"metrics\": {\"score\": %s, \"same\": 7%s}}\\n' $s $seed \"$fall\" $((seed * k)) \"$extra\" "
                         "> \"$out/summary.json\"\n"
                         "[ $ok = 1 ]\n";
  fs::permissions(fake, fs::perms::owner_all);
  return fake;
}

const std::string kCompareTrial =
    "stand --trials 3 --seed 10 --set camera.enabled=false --randomize 'robot.base_position[2]=0.48:0.52'";

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(CampaignArgs, CompareParsing) {
  auto c = sag::app::parseCompare("arm.mode=impedance, full_arm_ibvs ,velocity");
  EXPECT_EQ(c.key, "arm.mode");
  EXPECT_EQ(c.values, (std::vector<std::string>{"impedance", "full_arm_ibvs", "velocity"}));
  EXPECT_EQ(c.canonical(), "arm.mode=impedance,full_arm_ibvs,velocity");
  // Commas inside a list belong to the value.
  c = sag::app::parseCompare("objects.bottle_position=[1.6,-0.3,0.6],[1.8,-0.3,0.6]");
  EXPECT_EQ(c.values, (std::vector<std::string>{"[1.6,-0.3,0.6]", "[1.8,-0.3,0.6]"}));
  EXPECT_EQ(sag::app::compareDirName("objects.bottle_position", "[1.6, -0.3,0.6]"),
            "objects.bottle_position=_1.6__-0.3_0.6_");
  EXPECT_EQ(sag::app::compareDirName("arm.mode", "velocity"), "arm.mode=velocity");
  auto err = [](const std::string& a) { return inputErrorOf([&] { (void)sag::app::parseCompare(a); }); };
  EXPECT_NE(err("arm.mode").find("--compare arm.mode: expected KEY=V1,V2,..."), std::string::npos) << err("arm.mode");
  EXPECT_NE(err("arm.mode=").find("empty value list"), std::string::npos);
  EXPECT_NE(err("arm.mode=hold").find("only one value ('hold')"), std::string::npos);
  EXPECT_NE(err("arm.mode=hold,velocity,hold").find("the value 'hold' is given twice"), std::string::npos);
  EXPECT_NE(err("arm.mode=hold,,velocity").find("value 2 is empty"), std::string::npos);
  EXPECT_NE(err("x=[1,2").find("unbalanced brackets"), std::string::npos);
}

TEST(CampaignPlan, CompareRunsTheSameTrialsPerConfiguration) {
  CampaignOptions o;
  o.scenario = "stand";
  o.trials = 3;
  o.seed = 10;
  o.out_dir = "unused";
  o.sets = {"camera.enabled=false"};
  o.randomize = {"robot.base_position[2]=0.48:0.52"};
  const auto single = sag::app::planCampaign(o);
  o.compare = "arm.mode=hold,velocity";
  const auto plan = sag::app::planCampaign(o);
  ASSERT_EQ(plan.configs.size(), 2u);
  EXPECT_EQ(plan.compare_key, "arm.mode");
  EXPECT_EQ(plan.configs[1].set, "arm.mode=velocity");
  EXPECT_EQ(plan.configs[1].dir, "arm.mode=velocity");
  ASSERT_EQ(plan.all.size(), 6u);
  for (int k = 0; k < 6; ++k) {  // trial index major, configuration minor
    const auto& t = plan.all[k];
    EXPECT_EQ(t.index, k / 2);
    EXPECT_EQ(t.config, k % 2);
    EXPECT_EQ(t.seed, 10 + k / 2);
    EXPECT_EQ(t.values, single.all[k / 2].values);  // the same draws in every configuration
    EXPECT_EQ(t.dir, plan.configs[k % 2].dir + "/trial-000" + std::to_string(k / 2));
    // The campaign's --set, the configuration's, then the randomised keys.
    ASSERT_EQ(t.sets.size(), 3u);
    EXPECT_EQ(t.sets[0], "camera.enabled=false");
    EXPECT_EQ(t.sets[1], plan.configs[k % 2].set);
    EXPECT_EQ(t.sets[2], single.all[k / 2].sets[1]);
  }
  EXPECT_NE(plan.id, single.id);
  o.compare = "arm.mode=velocity,hold";  // the baseline is part of the campaign
  EXPECT_NE(sag::app::planCampaign(o).id, plan.id);
  o.compare = "arm.mode=hold, velocity";  // the same values
  EXPECT_EQ(sag::app::planCampaign(o).id, plan.id);
}

TEST(CampaignCli, CompareSideBySideEqualsSeparateCampaigns) {
  const fs::path dir = tempDir("compare");
  const fs::path fake = writeFakeTrial(dir);
  const std::string env = "SAG_CAMPAIGN_EXE=" + fake.string() + " FAKE_ORDER=" + (dir / "order.txt").string() + " ";
  const fs::path out = dir / "out";
  Result r = shell(env + SAG_BINARY + " campaign " + kCompareTrial +
                   " --compare arm.mode=hold,velocity --jobs 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("arm.mode=velocity: 3 trials, 2 succeeded"), std::string::npos) << r.output;
  // Started interleaved (one job): every configuration progresses.
  EXPECT_EQ(readText(dir / "order.txt"), "10 hold\n10 velocity\n11 hold\n11 velocity\n12 hold\n12 velocity\n");
  const auto c = readJson(out / "campaign.json");
  EXPECT_EQ(c["compare"]["key"], "arm.mode");
  EXPECT_EQ(c["compare"]["values"], nlohmann::json({"hold", "velocity"}));
  EXPECT_EQ(c["compare"]["dirs"], nlohmann::json({"arm.mode=hold", "arm.mode=velocity"}));
  EXPECT_EQ(c["n_trials"].get<int>(), 3);
  EXPECT_EQ(c["completed_trials"].get<int>(), 6);
  EXPECT_EQ(c["seeds"], nlohmann::json({10, 11, 12}));
  ASSERT_EQ(c["configurations"].size(), 2u);
  const auto& hold = c["configurations"][0];
  const auto& vel = c["configurations"][1];
  ASSERT_EQ(hold["trials"].size(), 3u);
  ASSERT_EQ(vel["trials"].size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& th = hold["trials"][i];
    const auto& tv = vel["trials"][i];
    EXPECT_EQ(th["seed"].get<int>(), 10 + i);
    EXPECT_EQ(tv["seed"].get<int>(), 10 + i);
    EXPECT_EQ(th["values"], tv["values"]);  // the same draws
    EXPECT_EQ(th["config"], "arm.mode=hold");
    EXPECT_EQ(tv["config_index"].get<int>(), 1);
    EXPECT_EQ(tv["dir"], "arm.mode=velocity/trial-000" + std::to_string(i));
    EXPECT_NE(readText(out / tv["dir"].get<std::string>() / "args.txt").find("--set arm.mode=velocity"),
              std::string::npos);
    EXPECT_NE(tv["rerun"].get<std::string>().find(" --set arm.mode=velocity --set 'robot.base_position=["),
              std::string::npos)
        << tv["rerun"];
    EXPECT_EQ(tv["metrics"]["score"].get<double>(), 3 * (10 + i));
  }
  EXPECT_EQ(hold["successes"].get<int>(), 2);  // seeds 10, 11
  EXPECT_EQ(vel["successes"].get<int>(), 2);   // seeds 10, 12
  EXPECT_EQ(vel["failure_reasons"]["fake fall (velocity)"].get<int>(), 1);

  // Each configuration's block is the campaign run alone with --set arm.mode=V: same trials, same statistics.
  for (int k = 0; k < 2; ++k) {
    const std::string mode = k == 0 ? "hold" : "velocity";
    const fs::path alone = dir / ("alone_" + mode);
    r = shell(env.substr(0, env.find(' ') + 1) + SAG_BINARY + " campaign " + kCompareTrial + " --set arm.mode=" + mode +
              " --jobs 2 --out " + alone.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const auto a = readJson(alone / "campaign.json");
    const auto& b = c["configurations"][k];
    EXPECT_FALSE(a.contains("compare"));
    EXPECT_FALSE(a.contains("configurations"));
    for (const char* key : {"completed_trials", "successes", "success_rate", "success_rate_ci95",
                            "success_rate_ci95_method", "metrics", "failure_reasons"}) {
      EXPECT_EQ(b[key], a[key]) << mode << " " << key;
    }
    ASSERT_EQ(a["trials"].size(), 3u);
    for (int i = 0; i < 3; ++i) {
      for (const char* key : {"seed", "values", "rerun", "exit_code", "success", "failure", "metrics"}) {
        EXPECT_EQ(b["trials"][i][key], a["trials"][i][key]) << mode << " " << i << " " << key;
      }
    }
  }

  // Paired, against the baseline hold: score d = 2 x seed on every seed; success: 10 both, 11 only hold, 12 only
  // velocity; `same` equal everywhere; `only_velocity` has no pair.
  ASSERT_EQ(c["paired"].size(), 1u);
  const auto& p = c["paired"][0];
  EXPECT_EQ(p["baseline"], "arm.mode=hold");
  EXPECT_EQ(p["config"], "arm.mode=velocity");
  EXPECT_EQ(p["seeds"].get<int>(), 3);
  EXPECT_EQ(p["success"]["both"].get<int>(), 1);
  EXPECT_EQ(p["success"]["only_baseline"].get<int>(), 1);
  EXPECT_EQ(p["success"]["only_config"].get<int>(), 1);
  EXPECT_EQ(p["success"]["neither"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(p["success"]["mean_diff"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(p["metrics"]["score"]["mean_diff"].get<double>(), 22.0);
  EXPECT_EQ(p["metrics"]["score"]["higher"].get<int>(), 3);
  EXPECT_EQ(p["metrics"]["score"]["lower"].get<int>(), 0);
  EXPECT_EQ(p["metrics"]["same"]["equal"].get<int>(), 3);
  EXPECT_FALSE(p["metrics"].contains("only_velocity"));

  // campaign.md: one table side by side, failure reasons per configuration, the paired rows.
  const std::string md = readText(out / "campaign.md");
  EXPECT_NE(md.find("| | `arm.mode=hold` | `arm.mode=velocity` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| success rate (95% Wilson interval) | 66.7% (20.8 - 93.9%) | 66.7% (20.8 - 93.9%) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `score` mean | 11 | 33 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `score` p95 | 11.9 | 35.7 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `only_velocity` mean | - | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| fake fall (hold) | 1 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `score` | 3 | +22 | 3 | 0 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| success (1/0; d > 0: only this one succeeded) | 3 | +0.0 pts | 1 | 1 | 1 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("1 metric(s) equal on every seed, not listed."), std::string::npos) << md;
  EXPECT_NE(md.find("| trial-0001 | 11 |"), std::string::npos) << md;
  EXPECT_NE(md.find(" yes | no: fake fall (velocity) |"), std::string::npos) << md;
}

TEST(CampaignCli, BadCompareIsExitCode2AndRunsNothing) {
  const fs::path dir = tempDir("compare_bad");
  const fs::path fake = writeFakeTrial(dir);
  const fs::path out = dir / "out";
  const std::pair<const char*, const char*> cases[] = {
      {"--compare arm.mode", "--compare arm.mode: expected KEY=V1,V2,..."},
      {"--compare arm.mode=", "--compare arm.mode=: empty value list"},
      {"--compare arm.mode=hold", "--compare arm.mode=hold: only one value"},
      {"--compare arm.mode=hold,velocity,hold", "the value 'hold' is given twice"},
      {"--compare arm.mode=hold,,velocity", "value 2 is empty"},
      {"--compare arm.nosuch=a,b", "--compare arm.nosuch=a,b: unknown key 'arm.nosuch' (expected a documented key"},
      {"--compare arm.mode=hold,flying", "--compare arm.mode=hold,flying: the scenario rejects arm.mode=flying"},
      {"--compare 'robot.base_position=[0,0,0.5],[0,0,0.52]' --randomize 'robot.base_position[2]=0.48:0.52'",
       "'robot.base_position' is also randomised"},
      {"--compare arm.mode=hold,velocity --compare arm.mode=hold,impedance", "--compare"},
      {"--compare ''", "--compare: expected KEY=V1,V2,..."},
      {"--compare scenario.seed=1,2", "--compare scenario.seed=1,2: trial i has seed S + i"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = shell("SAG_CAMPAIGN_EXE=" + fake.string() + " " + SAG_BINARY +
                           " campaign stand --trials 2 " + args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

// A --compare campaign as two shards (each with every configuration), merged: the same as one run; a shard of
// another compare set (or of the campaign without --compare) is refused by its campaign id.
TEST(CampaignCli, CompareShardsMergeIntoOneRun) {
  const fs::path dir = tempDir("compare_shards");
  const fs::path fake = writeFakeTrial(dir);
  const std::string cli = "SAG_CAMPAIGN_EXE=" + fake.string() + " " + SAG_BINARY + " ";
  const std::string args = "campaign " + kCompareTrial + " --compare arm.mode=hold,velocity --jobs 2 ";
  Result r = shell(cli + args + "--out " + (dir / "one").string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (int s = 0; s < 2; ++s) {
    r = shell(cli + args + "--shard " + std::to_string(s) + "/2 --out " + (dir / ("s" + std::to_string(s))).string());
    ASSERT_EQ(r.code, 0) << r.output;
  }
  const auto s0 = readJson(dir / "s0" / "campaign.json");
  EXPECT_EQ(s0["seeds"], nlohmann::json({10, 12}));
  ASSERT_EQ(s0["configurations"].size(), 2u);
  EXPECT_EQ(s0["configurations"][1]["trials"].size(), 2u);  // trials 0 and 2 of every configuration
  EXPECT_EQ(s0["completed_trials"].get<int>(), 4);
  EXPECT_TRUE(fs::exists(dir / "s0" / "arm.mode=velocity" / "trial-0002" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "s0" / "arm.mode=velocity" / "trial-0001"));
  const fs::path merged = dir / "merged";
  r = shell(cli + "campaign-merge " + (dir / "s1").string() + " " + (dir / "s0").string() + " --out " + merged.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto one = readJson(dir / "one" / "campaign.json"), m = readJson(merged / "campaign.json");
  EXPECT_EQ(m["campaign_id"], one["campaign_id"]);
  EXPECT_EQ(m["compare"], one["compare"]);
  EXPECT_EQ(m["seeds"], one["seeds"]);
  EXPECT_EQ(m["completed_trials"].get<int>(), 6);
  EXPECT_EQ(m["paired"], one["paired"]);
  ASSERT_EQ(m["configurations"].size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const auto& a = one["configurations"][k];
    const auto& b = m["configurations"][k];
    for (const char* key : {"value", "set", "dir", "completed_trials", "successes", "success_rate_ci95", "metrics",
                            "failure_reasons"}) {
      EXPECT_EQ(b[key], a[key]) << k << " " << key;
    }
    ASSERT_EQ(b["trials"].size(), 3u);
    for (int i = 0; i < 3; ++i) {
      for (const char* key : {"index", "seed", "values", "rerun", "success", "metrics", "config"}) {
        EXPECT_EQ(b["trials"][i][key], a["trials"][i][key]) << k << " " << i << " " << key;
      }
      EXPECT_TRUE(fs::exists(merged / b["trials"][i]["dir"].get<std::string>() / "summary.json"));
    }
  }
  EXPECT_NE(readText(merged / "campaign.md").find("merged from 2 shards"), std::string::npos);

  // Another compare set, or no --compare: another campaign.
  r = shell(cli + "campaign " + kCompareTrial + " --compare arm.mode=hold,impedance --jobs 2 --shard 1/2 --out " +
            (dir / "other").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = shell(cli + "campaign-merge " + (dir / "s0").string() + " " + (dir / "other").string() + " --out " +
            (dir / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find((dir / "other").string() + ": a shard of another campaign"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--compare arm.mode=hold,impedance"), std::string::npos) << r.output;
  r = shell(cli + "campaign " + kCompareTrial + " --jobs 2 --shard 1/2 --out " + (dir / "plain").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = shell(cli + "campaign-merge " + (dir / "s0").string() + " " + (dir / "plain").string() + " --out " +
            (dir / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("a shard of another campaign"), std::string::npos) << r.output;
}

// --resume: a campaign stopped part-way (a trial killed before its record was written, a torn trial.json) runs
// only the trials it lacks, and the result is the uninterrupted campaign's; another campaign, another executable
// or an interrupted trial is never kept.
TEST(CampaignCli, ResumeRunsOnlyTheTrialsItLacks) {
  const fs::path dir = tempDir("resume");
  const fs::path fake = writeFakeTrial(dir);
  const fs::path order = dir / "order.txt";
  const std::string env = "SAG_CAMPAIGN_EXE=" + fake.string() + " FAKE_ORDER=" + order.string() + " ";
  const std::string args = " campaign " + kCompareTrial + " --compare arm.mode=hold,velocity --jobs 1 ";
  const fs::path out = dir / "out";
  Result r = shell(env + SAG_BINARY + args + "--out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto whole = readJson(out / "campaign.json");
  for (const char* t : {"arm.mode=hold/trial-0000", "arm.mode=velocity/trial-0002"}) {
    const auto kept = readJson(out / t / "trial.json");
    EXPECT_EQ(kept["campaign_id"], whole["campaign_id"]);
    EXPECT_EQ(kept["record"]["dir"], t);
  }

  // Trial 1 of hold killed before its record (no trial.json); trial 2 of velocity's record torn.
  fs::remove(out / "arm.mode=hold/trial-0001/trial.json");
  { std::ofstream(out / "arm.mode=velocity/trial-0002/trial.json") << "{\"campaign_id\": \"" ; }
  fs::remove(order);
  r = shell(env + SAG_BINARY + args + "--resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readText(order), "11 hold\n12 velocity\n");  // only those two ran
  EXPECT_NE(r.output.find(": 4 trial(s) kept from an earlier run of this campaign"), std::string::npos) << r.output;
  const auto resumed = readJson(out / "campaign.json");
  EXPECT_EQ(resumed["resumed_trials"].get<int>(), 4);
  EXPECT_EQ(resumed["completed_trials"], whole["completed_trials"]);
  EXPECT_EQ(resumed["paired"], whole["paired"]);
  for (int k = 0; k < 2; ++k) {
    const auto& a = whole["configurations"][k];
    const auto& b = resumed["configurations"][k];
    for (const char* key : {"completed_trials", "successes", "success_rate_ci95", "metrics", "failure_reasons"}) {
      EXPECT_EQ(b[key], a[key]) << k << " " << key;
    }
    for (int i = 0; i < 3; ++i) {
      for (const char* key : {"index", "seed", "dir", "values", "rerun", "success", "failure", "metrics"}) {
        EXPECT_EQ(b["trials"][i][key], a["trials"][i][key]) << k << " " << i << " " << key;
      }
    }
  }

  // Everything is kept now: nothing runs.
  fs::remove(order);
  r = shell(env + SAG_BINARY + args + "--resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(order)) << readText(order);
  EXPECT_EQ(readJson(out / "campaign.json")["resumed_trials"].get<int>(), 6);

  // An interrupted trial is run again.
  {
    auto j = readJson(out / "arm.mode=hold/trial-0002/trial.json");
    j["record"]["interrupted"] = true;
    std::ofstream(out / "arm.mode=hold/trial-0002/trial.json") << j.dump();
  }
  r = shell(env + SAG_BINARY + args + "--resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readText(order), "12 hold\n");

  // Another executable (the same script with one more line) or another campaign (one more --set): all six run.
  const fs::path other_exe = dir / "fake_trial_v2.sh";
  std::ofstream(other_exe) << readText(fake) << "# v2\n";
  fs::permissions(other_exe, fs::perms::owner_all);
  fs::remove(order);
  r = shell("SAG_CAMPAIGN_EXE=" + other_exe.string() + " FAKE_ORDER=" + order.string() + " " + SAG_BINARY + args +
            "--resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readText(order), "10 hold\n10 velocity\n11 hold\n11 velocity\n12 hold\n12 velocity\n");
  fs::remove(order);
  r = shell(env + SAG_BINARY + args + "--set 'arm.shelbow_kp=[100,50,50]' --resume --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string ran = readText(order);
  EXPECT_EQ(std::count(ran.begin(), ran.end(), '\n'), 6) << ran;

  // Without --resume every trial runs again.
  fs::remove(order);
  r = shell(env + SAG_BINARY + args + "--out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(readText(order), "10 hold\n10 velocity\n11 hold\n11 velocity\n12 hold\n12 velocity\n");
  EXPECT_FALSE(readJson(out / "campaign.json").contains("resumed_trials"));
}

// Progress where stderr is not a terminal (a log file, as under nohup or a batch system): whole lines, at most
// one per log_every_s, so that a long campaign's log shows how far it is without a line per trial.
TEST(CampaignProgress, ALogFileGetsWholeLinesAtTheGivenInterval) {
  const fs::path dir = tempDir("progress");
  const fs::path fake = writeFakeTrial(dir);
  ASSERT_EQ(setenv("SAG_CAMPAIGN_EXE", fake.c_str(), 1), 0);
  CampaignOptions o;
  o.scenario = "stand";
  o.trials = 3;
  o.jobs = 1;
  o.seed = 10;
  o.sets = {"camera.enabled=false"};
  o.out_dir = (dir / "every").string();
  o.log_every_s = 0;  // a line at every trial
  testing::internal::CaptureStderr();
  (void)sag::app::runCampaign(o);
  const std::string every = testing::internal::GetCapturedStderr();
  EXPECT_NE(every.find("[campaign] 1/3 done, 1 ok"), std::string::npos) << every;  // seed 10 succeeds (hold)
  EXPECT_NE(every.find("[campaign] 3/3 done, 2 ok"), std::string::npos) << every;
  EXPECT_EQ(every.find('\r'), std::string::npos) << every;  // no terminal redraws in a file

  o.out_dir = (dir / "hourly").string();
  o.log_every_s = 3600;
  testing::internal::CaptureStderr();
  (void)sag::app::runCampaign(o);
  const std::string hourly = testing::internal::GetCapturedStderr();
  unsetenv("SAG_CAMPAIGN_EXE");
  EXPECT_EQ(hourly.find("[campaign]"), std::string::npos) << hourly;  // the campaign took less than an hour
}
