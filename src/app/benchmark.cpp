// The benchmark's spec and its run: one campaign per category (app/benchmark.h).
#include "app/benchmark.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "app/campaign.h"
#include "app/interrupt.h"
#include "app/scenario.h"
#include "common/config.h"
#include "robot/model/robot_model.h"

namespace sag::app {

namespace fs = std::filesystem;

namespace {

std::string resolveBenchmark(const std::string& s) {
  if (fs::is_regular_file(s)) return s;
  const fs::path named = fs::path(sagRoot()) / "config" / "benchmarks" / (s + ".yaml");
  if (fs::is_regular_file(named)) return named.string();
  std::string list;
  const fs::path dir = fs::path(sagRoot()) / "config" / "benchmarks";
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".yaml") list += (list.empty() ? "" : ", ") + e.path().stem().string();
    }
  }
  throw InputError("unknown benchmark '" + s + "': not a YAML file and not one of: " + list);
}

template <class T>
T need(const YAML::Node& n, const std::string& file, const std::string& key, const char* expected) {
  if (!n) throw InputError(file + ": key '" + key + "': missing (expected " + expected + ")");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file + ": key '" + key + "': expected " + expected);
  }
}

}  // namespace

BenchmarkSpec loadBenchmark(const std::string& name_or_path) {
  BenchmarkSpec b;
  b.file = resolveBenchmark(name_or_path);
  b.name = fs::path(b.file).stem().string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(b.file);
  } catch (const YAML::Exception& e) {
    throw InputError(b.file + ": not valid YAML: " + e.what());
  }
  const YAML::Node n = root["benchmark"];
  if (!n || !n.IsMap()) throw InputError(b.file + ": key 'benchmark': missing (expected a mapping)");
  b.description = n["description"] ? need<std::string>(n["description"], b.file, "benchmark.description", "text") : "";
  b.scenario = need<std::string>(n["scenario"], b.file, "benchmark.scenario", "a scenario name");
  resolveScenario(b.scenario);  // an unknown one is named now
  b.anchor = n["anchor"] ? need<std::string>(n["anchor"], b.file, "benchmark.anchor", "text") : "";
  const YAML::Node cats = n["categories"];
  if (!cats || !cats.IsMap() || cats.size() == 0) {
    throw InputError(b.file + ": key 'benchmark.categories': expected a mapping of category: {scenes, first_seed}");
  }
  for (const auto& c : cats) {
    BenchmarkCategory bc;
    bc.name = c.first.as<std::string>();
    const std::string key = "benchmark.categories." + bc.name;
    bc.scenes = need<int>(c.second["scenes"], b.file, key + ".scenes", "an integer >= 1");
    bc.first_seed = need<long>(c.second["first_seed"], b.file, key + ".first_seed", "an integer >= 0");
    if (bc.scenes < 1) throw InputError(b.file + ": key '" + key + ".scenes': expected an integer >= 1");
    if (bc.first_seed < 0) throw InputError(b.file + ": key '" + key + ".first_seed': expected an integer >= 0");
    b.categories.push_back(bc);
  }
  if (const YAML::Node s = n["set"]) {
    if (!s.IsSequence()) throw InputError(b.file + ": key 'benchmark.set': expected a list of key=value");
    for (const auto& e : s) b.sets.push_back(need<std::string>(e, b.file, "benchmark.set", "key=value"));
  }
  if (const YAML::Node g = n["goal"]) {
    b.goal_overall = need<double>(g["overall"], b.file, "benchmark.goal.overall", "a fraction in [0, 1]");
    b.goal_per_category = need<double>(g["per_category"], b.file, "benchmark.goal.per_category", "a fraction in [0, 1]");
  }
  // Each category must be one the scenario takes (the scene.category key checks it).
  for (const auto& c : b.categories) {
    std::vector<std::string> sets = b.sets;
    sets.push_back("scene.category=" + c.name);
    try {
      loadScenario(b.scenario, sets);
    } catch (const InputError& e) {
      throw InputError(b.file + ": key 'benchmark.categories." + c.name + "': " + e.what());
    }
  }
  return b;
}

nlohmann::ordered_json runBenchmark(const BenchmarkOptions& o) {
  const BenchmarkSpec spec = loadBenchmark(o.benchmark);
  if (o.out_dir.empty()) throw InputError("--out: expected the benchmark's folder");
  for (const auto& c : spec.categories) {
    CampaignOptions co;
    co.scenario = spec.scenario;
    co.trials = o.scenes > 0 ? std::min(o.scenes, c.scenes) : c.scenes;
    co.jobs = o.jobs;
    co.seed = c.first_seed;
    co.sets = spec.sets;
    co.sets.insert(co.sets.end(), o.sets.begin(), o.sets.end());
    co.sets.push_back("scene.category=" + c.name);
    co.shard = o.shard;
    co.resume = o.resume;
    co.progress = o.progress;
    co.keep_mcap = o.keep_mcap;
    co.out_dir = (fs::path(o.out_dir) / c.name).string();
    co.command_line = o.command_line + "  [category " + c.name + "]";
    if (o.progress) std::fprintf(stderr, "[benchmark] %s: %d scenes from seed %ld\n", c.name.c_str(), co.trials, c.first_seed);
    runCampaign(co);
    if (stopSignal()) break;  // the report then says which categories are missing
  }
  if (stopSignal()) return {};
  return reportBenchmark(spec, o.out_dir, o.command_line);
}

}  // namespace sag::app
