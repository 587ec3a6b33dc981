// Campaigns: many seeded runs of one scenario, J at a time, and the statistics of their outcome.
//   sag campaign SCENARIO --trials N [--jobs J] [--seed S] [--randomize KEY=LO:HI ...] [--set ...]
//                [--compare KEY=V1,V2,...] [--shard I/K] [--resume] --out DIR
//   sag campaign-merge DIR1 DIR2 ... --out DIR
// Why separate processes: a trial is exactly `sag run` (same code path, same run folder, same exit codes), a
// trial that crashes cannot take the campaign with it, and a trial is rerun from its seed and --set values
// alone (each record carries the command). Trial i has seed S + i and draws its randomised keys from a
// std::mt19937_64 seeded with (S, i): the draws do not depend on J, on the shard or on the other trials,
// so K shards of a campaign run the very trials of the whole campaign and merge into the same table.
// Outputs: DIR/trial-XXXX/ (each trial's run folder, with run.log: the child's stdout and stderr),
// DIR/campaign.json (the plan, every trial, the statistics) and DIR/campaign.md (the same as tables).
// --compare KEY=V1,V2,...: every configuration c runs the same N trials (same seeds, same draws) with
// --set KEY=Vc after the campaign's own --set values, into DIR/<KEY=Vc>/trial-XXXX/; campaign.json holds one
// block per configuration (the statistics and trials of a single campaign) and the paired comparison of
// every configuration with the first (the baseline), seed by seed; campaign.md puts them side by side.
// Each finished trial also leaves its record in DIR/.../trial-XXXX/trial.json, with the campaign's id and the
// trial executable's fingerprint: --resume keeps the trials whose trial.json matches (same campaign, same trial,
// same executable, not interrupted) and runs only the others, so a campaign stopped by a signal, a kill or the
// end of a session goes on where it was.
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

// --compare KEY=V1,V2,...: one key, at least 2 distinct values, each as --set takes it (commas inside [...] or
// {...} belong to the value). Syntax only; throws InputError naming --compare.
struct CompareSpec {
  std::string text;  // as given
  std::string key;
  std::vector<std::string> values;
  std::string canonical() const;  // KEY=V1,V2,... (trimmed), for the campaign id
};
CompareSpec parseCompare(const std::string& arg);
// The folder of configuration `value`: KEY=V with characters other than [A-Za-z0-9._=+-] as '_' (at most 80).
std::string compareDirName(const std::string& key, const std::string& value);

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
  std::string compare;                 // KEY=V1,V2,... or empty
  std::string shard;                   // "I/K" or empty
  std::string out_dir;
  std::string command_line;  // for the record
  bool progress = true;      // progress on stderr: a line redrawn on a terminal, else one per log_every_s
  double log_every_s = 60;   // the progress lines' interval when stderr is not a terminal (a log file) [s]
  bool resume = false;       // keep the matching finished trials already in out_dir (trial.json)
  std::string keep_mcap = "failed";  // the trials' run.mcap: all, failed (removed from the successes) or none
};

// One trial as planned: its seed, its draws and the exact `sag run` arguments (without --out).
struct TrialPlan {
  int index = 0;
  std::int64_t seed = 0;
  std::vector<double> values;     // one per randomize spec
  std::vector<std::string> sets;  // --set arguments: the campaign's, the compare KEY=Vc, the randomised keys
  std::string dir;                // trial-XXXX, or <KEY=Vc>/trial-XXXX with --compare
  int config = -1;                // the configuration (index into CampaignPlan::configs); -1: no --compare
};

// One configuration of a --compare campaign.
struct CompareConfig {
  std::string value;  // Vc as given
  std::string set;    // KEY=Vc
  std::string dir;    // compareDirName(), unique within the campaign
};

struct CampaignPlan {
  std::string scenario;
  std::int64_t seed = 0;
  int trials = 0;
  ShardSpec shard;
  std::vector<RandomizeSpec> randomize;
  std::vector<std::string> sets;
  std::string compare_key;            // empty: no --compare
  std::vector<CompareConfig> configs;  // empty: no --compare
  std::string id;                 // campaignId()
  // Every trial of the campaign (not only this shard's). With --compare: N x C trials, trial index major and
  // configuration minor (i0c0, i0c1, ..., i1c0, ...), the order they are started in.
  std::vector<TrialPlan> all;
};

// Validates everything up front (the scenario loads with the sets, every randomize spec, N, the seeds, the
// shard) and plans every trial. Throws InputError naming the argument.
CampaignPlan planCampaign(const CampaignOptions& options);

// A hash (16 hex digits) of what decides the trials: scenario, N, S, randomize specs, sets and the compare
// key and values (CompareSpec::canonical(); empty: no --compare, the id of the campaign without it).
std::string campaignId(const std::string& scenario, int trials, std::int64_t seed,
                       const std::vector<std::string>& randomize, const std::vector<std::string>& sets,
                       const std::string& compare = "");

// FNV-1a 64 of a file's bytes as 16 hex digits (the trial executable's fingerprint in trial.json); empty when
// the file cannot be read.
std::string fileFingerprint(const std::string& path);

// `sag run SCENARIO --seed N --set ...` quoted for a POSIX shell.
std::string rerunCommand(const std::string& sag, const std::string& scenario, const TrialPlan& trial);
std::string shellQuote(const std::string& s);

// The statistics of a list of trial records (campaign.json's "trials"): success rate, Wilson interval,
// mean/p50/p95/n of every metric, failure reasons counted.
nlohmann::ordered_json campaignStatistics(const nlohmann::ordered_json& trials);
// The paired comparison of a --compare campaign: for each configuration after the first, against the first
// (the baseline), trial by trial (same seed, same draws): success (both, neither, only one) and, for every
// metric both have, n, the mean of the per-seed difference (configuration - baseline) and the number of seeds
// where it is higher, lower, equal. `configs`: campaign.json's "configurations" (each with its trials).
nlohmann::ordered_json pairedComparison(const nlohmann::ordered_json& configs);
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
