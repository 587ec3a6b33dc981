// Campaigns: many seeded runs of one scenario, J at a time, and the statistics of their outcome.
//   sag campaign SCENARIO --trials N [--jobs J] [--seed S] [--randomize KEY=LO:HI ...] [--set ...]
//                [--shard I/K] --out DIR
//   sag campaign-merge DIR1 DIR2 ... --out DIR
// Why separate processes: a trial is exactly `sag run` (same code path, same run folder, same exit codes), a
// trial that crashes cannot take the campaign with it, and a trial is rerun from its seed and --set values
// alone (each record carries the command). Trial i has seed S + i and draws its randomised keys from a
// std::mt19937_64 seeded with (S, i): the draws do not depend on J, on the shard or on the other trials,
// so K shards of a campaign run the very trials of the whole campaign and merge into the same table.
// Outputs: DIR/trial-XXXX/ (each trial's run folder, with run.log: the child's stdout and stderr),
// DIR/campaign.json (the plan, every trial, the statistics) and DIR/campaign.md (the same as tables).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config.h"

namespace sag::app {

// --randomize KEY=LO:HI, or KEY[i]=LO:HI for element i of a list key; drawn uniformly in [LO, HI].
struct RandomizeSpec {
  std::string text;  // as given, for messages and the records
  std::string key;   // a documented key (config/defaults.yaml)
  int index = -1;    // list element; -1: a scalar key
  double lo = 0, hi = 0;
  bool integer = false;  // an integer key (e.g. throws.count): integers drawn in [ceil LO, floor HI]
  std::string name() const { return index < 0 ? key : key + "[" + std::to_string(index) + "]"; }
};

// Syntax only (KEY=LO:HI, LO < HI, finite numbers). Throws InputError naming the argument.
RandomizeSpec parseRandomize(const std::string& arg);
// Checks the spec against the scenario's configuration: a known numeric key (or a list of numbers and an
// index in range), and sets `integer` from the key's type. Throws InputError naming the argument.
void checkRandomize(RandomizeSpec& spec, const Config& config);

// --shard I/K: the trials with index % K == I.
struct ShardSpec {
  int index = 0, count = 1;
};
ShardSpec parseShard(const std::string& arg);  // throws InputError naming --shard

// Statistics. percentile: linear interpolation between order statistics (numpy's default), p in [0, 1];
// NaN for no values. wilsonInterval: the 95% Wilson score interval of successes/n ([0, 1] for n = 0).
double percentile(std::vector<double> values, double p);
struct Interval {
  double lo = 0, hi = 1;
};
Interval wilsonInterval(int successes, int n, double z = 1.959963984540054);

// The value trial `trial` draws for each spec (in the order given), from mt19937_64 seeded with (seed, trial).
std::vector<double> drawTrial(const std::vector<RandomizeSpec>& specs, std::int64_t seed, int trial);

struct CampaignOptions {
  std::string scenario;  // name or YAML path, as given
  int trials = 0;
  int jobs = 0;            // 0: the number of cores
  std::int64_t seed = -1;  // -1: the scenario's scenario.seed
  std::vector<std::string> randomize;  // KEY=LO:HI
  std::vector<std::string> sets;       // key=value, applied to every trial before the randomised keys
  std::string shard;                   // "I/K" or empty
  std::string out_dir;
  std::string command_line;  // for the record
  bool progress = true;      // a progress line on stderr when it is a terminal
};

// One trial as planned: its seed, its draws and the exact `sag run` arguments (without --out).
struct TrialPlan {
  int index = 0;
  std::int64_t seed = 0;
  std::vector<double> values;     // one per randomize spec
  std::vector<std::string> sets;  // --set arguments: the campaign's, then the randomised keys
  std::string dir;                // trial-XXXX
};

struct CampaignPlan {
  std::string scenario;
  std::int64_t seed = 0;
  int trials = 0;
  ShardSpec shard;
  std::vector<RandomizeSpec> randomize;
  std::vector<std::string> sets;
  std::string id;                 // campaignId()
  std::vector<TrialPlan> all;     // every trial of the campaign (not only this shard's)
};

// Validates everything up front (the scenario loads with the sets, every randomize spec, N, the seeds, the
// shard) and plans every trial. Throws InputError naming the argument.
CampaignPlan planCampaign(const CampaignOptions& options);

// A hash (16 hex digits) of what decides the trials: scenario, N, S, randomize specs and sets.
std::string campaignId(const std::string& scenario, int trials, std::int64_t seed,
                       const std::vector<std::string>& randomize, const std::vector<std::string>& sets);

// `sag run SCENARIO --seed N --set ...` quoted for a POSIX shell.
std::string rerunCommand(const std::string& sag, const std::string& scenario, const TrialPlan& trial);
std::string shellQuote(const std::string& s);

// The statistics of a list of trial records (campaign.json's "trials"): success rate, Wilson interval,
// mean/p50/p95/n of every metric, failure reasons counted.
nlohmann::ordered_json campaignStatistics(const nlohmann::ordered_json& trials);
// campaign.md from campaign.json.
std::string campaignMarkdown(const nlohmann::ordered_json& campaign);

// Runs this shard's trials and writes DIR/campaign.json and DIR/campaign.md; returns the campaign.json.
// The child executable is /proc/self/exe, or $SAG_CAMPAIGN_EXE (a wrapper: tests, valgrind, ...).
nlohmann::ordered_json runCampaign(const CampaignOptions& options);

// Joins the campaign.json of every shard of ONE campaign (each exactly once) into out_dir's campaign.json and
// campaign.md. Throws InputError naming the folder: a shard of another campaign, a duplicate, a missing one.
nlohmann::ordered_json mergeCampaigns(const std::vector<std::string>& dirs, const std::string& out_dir,
                                      const std::string& command_line);

}  // namespace sag::app
