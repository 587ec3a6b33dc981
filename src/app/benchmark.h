// `sag benchmark NAME`: a fixed set of seeded scenes run as one campaign per category (app/campaign.h: jobs,
// shards, --resume, Slurm as campaigns do), and one report over them (issue 27's sag-rooms: 200 generated rooms
// in six categories). The spec is config/benchmarks/NAME.yaml (or a path):
//
//   benchmark:
//     description: "..."
//     scenario: sag-room
//     categories:                    # the scenes of each: seeds first_seed .. first_seed + scenes - 1
//       open: {scenes: 34, first_seed: 1000}
//       ...
//     set: [key=value, ...]          # for every scene (optional)
//     goal: {overall: 0.90, per_category: 0.80}
//     anchor: "..."                  # a published figure to compare with (optional)
//
// DIR/<category>/ is that category's campaign (trial-XXXX/, campaign.json, campaign.md); DIR/benchmark.json and
// DIR/benchmark.md hold, per category and overall, the success rate with its Wilson interval, the time to grasp,
// the collisions and the failure reasons (numbers in them replaced by N, so that alike failures count together),
// and DIR/failures.png the failed scenes' failure_frame.png side by side (app/failure_frame.h).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sag::app {

struct BenchmarkCategory {
  std::string name;  // the scenario's scene.category
  int scenes = 0;
  long first_seed = 0;
};

struct BenchmarkSpec {
  std::string name, file, description, scenario, anchor;
  std::vector<BenchmarkCategory> categories;
  std::vector<std::string> sets;
  double goal_overall = 0, goal_per_category = 0;
};

// NAME (config/benchmarks/NAME.yaml) or a path. Throws InputError naming the file and the key.
BenchmarkSpec loadBenchmark(const std::string& name_or_path);

struct BenchmarkOptions {
  std::string benchmark;  // NAME or path
  int jobs = 0;           // 0: the number of cores
  int scenes = 0;         // > 0: only the first this many scenes of each category (CI's short version)
  std::vector<std::string> sets;  // after the spec's own
  std::string shard;      // I/K, passed to each category's campaign
  bool resume = false;
  bool progress = true;
  std::string keep_mcap = "failed";  // CampaignOptions::keep_mcap
  std::string out_dir;
  std::string command_line;
};

// Runs every category's campaign into out_dir/<category>/, then writes the report; returns benchmark.json.
nlohmann::ordered_json runBenchmark(const BenchmarkOptions& o);

// The report over the categories' campaign.json (already in dir/<category>/): benchmark.json, benchmark.md,
// failures.png. Returns benchmark.json.
nlohmann::ordered_json reportBenchmark(const BenchmarkSpec& spec, const std::string& dir,
                                       const std::string& command_line);

// A failure reason with its numbers replaced by N ("Search: nowhere left to look from (N places worth it ...)").
std::string failureClass(const std::string& reason);

}  // namespace sag::app
