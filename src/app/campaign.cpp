// `sag campaign`: the trials run as child processes, a few at a time, with progress, resume and interruption.
#include "app/campaign.h"
#include "app/campaign_detail.h"
#include "app/run_summary.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "app/interrupt.h"
#include "app/scenario.h"
#include "common/spawn.h"

namespace sag::app {

using namespace campaign_detail;

namespace {

using Clock = std::chrono::steady_clock;

// The campaign's progress line: on a terminal one line redrawn at each trial; otherwise (a log file) a line a
// minute at most. Counts what finished, in all and per --compare configuration.
class CampaignProgress {
 public:
  CampaignProgress(const CampaignPlan& plan, size_t n, const CampaignOptions& o)
      : plan_(plan), n_(n), on_(o.progress), every_s_(o.log_every_s), tty_(isatty(STDERR_FILENO)),
        c_done_(std::max<size_t>(1, plan.configs.size()), 0), c_ok_(c_done_.size(), 0),
        c_total_(n / c_done_.size()), t0_(Clock::now()) {}
  void count(int config, bool success, bool resumed) {
    ++done_;
    resumed_ += resumed;
    ok_ += success;
    if (config >= 0) {
      ++c_done_[config];
      c_ok_[config] += success;
    }
    report();
  }
  void report() {
    if (!on_) return;
    const double el = elapsed();
    if (!tty_ && (done_ == 0 || el - last_line_ < every_s_)) return;
    last_line_ = el;
    const size_t ran = done_ - resumed_;  // the ETA from the trials run now
    const std::string eta = ran > 0 ? ", eta " + etaText(el / ran * (n_ - done_)) : "";
    const std::string kept_text = resumed_ > 0 ? ", " + std::to_string(resumed_) + " resumed" : "";
    std::string per;  // e.g. " (impedance 3/10 2 ok, velocity 4/10 4 ok)"
    for (size_t k = 0; k < plan_.configs.size(); ++k) {
      per += (k ? ", " : " (") + plan_.configs[k].value + " " + std::to_string(c_done_[k]) + "/" +
             std::to_string(c_total_) + " " + std::to_string(c_ok_[k]) + " ok";
    }
    if (!per.empty()) per += ")";
    std::fprintf(stderr, tty_ ? "\r[campaign] %zu/%zu done, %d ok%s%s%s   " : "[campaign] %zu/%zu done, %d ok%s%s%s\n",
                 done_, n_, ok_, per.c_str(), kept_text.c_str(), eta.c_str());
    std::fflush(stderr);
  }
  void end() const {
    if (on_ && tty_) std::fprintf(stderr, "\n");
  }
  size_t done() const { return done_; }
  size_t resumed() const { return resumed_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

 private:
  const CampaignPlan& plan_;
  size_t n_;
  bool on_;
  double every_s_;
  bool tty_;
  std::vector<int> c_done_, c_ok_;
  size_t c_total_;
  Clock::time_point t0_;
  size_t done_ = 0, resumed_ = 0;
  int ok_ = 0;
  double last_line_ = 0;
};

// --resume: the record of a finished trial of this very campaign, trial and executable, or null.
ojson keptRecord(const CampaignPlan& plan, const TrialPlan& t, const fs::path& out, const std::string& sag,
                 const std::string& exe_id) {
  std::ifstream in(out / t.dir / "trial.json");
  if (!in || exe_id.empty()) return nullptr;
  ojson j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception&) {
    return nullptr;  // not a record (e.g. edited by hand): run the trial again
  }
  if (!j.is_object() || j.value("campaign_id", "") != plan.id || j.value("executable_fnv1a", "") != exe_id ||
      !j.contains("record") || !j["record"].is_object()) {
    return nullptr;
  }
  const ojson& r = j["record"];
  if (r.value("index", -1) != t.index || r.value("dir", "") != t.dir ||
      r.value("rerun", "") != rerunCommand(sag, plan.scenario, t) || r.value("interrupted", false) ||
      !fs::exists(out / t.dir / "summary.json")) {
    return nullptr;
  }
  return r;
}

// Starts `sag run` of one trial into its folder (stdout and stderr to run.log). Returns posix_spawn's error code
// (0: started, *pid set).
int spawnTrial(const std::string& exe, const CampaignPlan& plan, const TrialPlan& t, const fs::path& dir, bool mcap,
               pid_t* pid) {
  std::error_code ec;
  fs::remove_all(dir, ec);  // a trial folder of an earlier campaign in the same place
  fs::create_directories(dir, ec);
  std::vector<std::string> args{exe, "run", plan.scenario, "--out", dir.string(),
                                "--seed", std::to_string(t.seed), "--no-video", "--no-plots"};
  if (!mcap) args.push_back("--no-mcap");
  for (const auto& s : t.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return spawnLogged(pid, exe, args, (dir / "run.log").string());
}

// campaign.json's description of the campaign (before its results).
ojson campaignHeader(const CampaignPlan& plan, const CampaignOptions& o, const std::vector<const TrialPlan*>& mine,
                     const std::string& sag, int jobs) {
  ojson c;
  c["campaign_id"] = plan.id;
  c["command_line"] = o.command_line;
  c["scenario"] = plan.scenario;
  c["scenario_file"] = resolveScenario(plan.scenario);
  c["n_trials"] = plan.trials;
  c["seed"] = plan.seed;
  ojson seeds = ojson::array();
  for (const auto* t : mine) {
    if (t->config <= 0) seeds.push_back(t->seed);  // with --compare, once per trial index
  }
  c["seeds"] = seeds;
  c["shard"] = {{"index", plan.shard.index}, {"count", plan.shard.count}};
  ojson rnd = ojson::array();
  for (const auto& s : plan.randomize) {
    rnd.push_back({{"arg", s.text}, {"name", s.name()}, {"key", s.key}, {"index", s.index >= 0 ? ojson(s.index) : ojson(nullptr)},
                   {"lo", s.lo}, {"hi", s.hi}, {"integer", s.integer}});
  }
  c["randomize"] = rnd;
  c["sets"] = plan.sets;
  if (!plan.configs.empty()) c["compare"] = compareJson(plan);
  c["sag"] = sag;
  c["jobs"] = jobs;
  return c;
}

// The trials of one campaign (or shard) being run: their records, written as each one ends.
struct TrialRun {
  const CampaignPlan& plan;
  const std::vector<const TrialPlan*>& mine;
  fs::path out;
  std::string sag, exe, exe_id;  // the campaign's executable; the trials' (SAG_CAMPAIGN_EXE) and its fingerprint
  std::vector<ojson> records;
  double resumed_wall = 0;
  std::string keep_mcap;  // CampaignOptions::keep_mcap

  // A trial's record; one that ran gets trial.json, which --resume reads.
  void finish(size_t slot, int status, bool spawned, const std::string& err, double wall, CampaignProgress& progress) {
    const TrialPlan& t = *mine[slot];
    records[slot] = trialRecord(t, plan.randomize, t.config >= 0 ? plan.configs[t.config].set : std::string(),
                                rerunCommand(sag, plan.scenario, t), out / t.dir, status, spawned, err, wall);
    if (spawned) {
      // run.mcap: for the trials someone will look into (--keep-mcap failed: the failures).
      std::error_code rm_ec;
      const bool drop = keep_mcap == "failed" && records[slot]["success"].get<bool>();
      if (drop) fs::remove(out / t.dir / "run.mcap", rm_ec);
      records[slot]["mcap"] = fs::exists(out / t.dir / "run.mcap", rm_ec) ? "run.mcap" : drop ? "removed" : "none";
      const ojson keep = {{"campaign_id", plan.id}, {"executable", exe}, {"executable_fnv1a", exe_id},
                          {"record", records[slot]}};
      // Written aside and renamed: a campaign killed meanwhile leaves no torn record.
      const fs::path tmp = out / t.dir / "trial.json.tmp";
      std::ofstream(tmp) << keep.dump(2) << "\n";
      std::error_code rename_ec;
      fs::rename(tmp, out / t.dir / "trial.json", rename_ec);
    }
    progress.count(t.config, records[slot]["success"].get<bool>(), false);
  }
  // Keeps the trial's earlier record (--resume) or starts it in the pool.
  void launch(size_t slot, bool resume, ProcessPool& pool, CampaignProgress& progress) {
    const TrialPlan& t = *mine[slot];
    if (resume) {
      ojson r = keptRecord(plan, t, out, sag, exe_id);
      if (!r.is_null()) {
        if (r.contains("wall_time_s") && r["wall_time_s"].is_number()) resumed_wall += r["wall_time_s"].get<double>();
        records[slot] = std::move(r);
        progress.count(t.config, records[slot]["success"].get<bool>(), true);
        return;
      }
    }
    pid_t pid = 0;
    const int rc = spawnTrial(exe, plan, t, out / t.dir, keep_mcap != "none", &pid);
    if (rc != 0) finish(slot, 0, false, exe + ": " + std::strerror(rc), 0.0, progress);
    else pool.add(pid, slot);
  }
};

// Stopped by a signal: the statistics are those of the trials that finished; the stopped ones (their folders
// hold what they reached) and the number never started are listed apart.
std::vector<ojson> keepFinished(std::vector<ojson>& records, size_t started, const std::vector<size_t>& stopped,
                                int signal, size_t n, ojson& c) {
  std::vector<ojson> finished;
  ojson stopped_records = ojson::array();
  for (size_t slot = 0; slot < started; ++slot) {
    const bool was_stopped = std::find(stopped.begin(), stopped.end(), slot) != stopped.end();
    if (was_stopped && records[slot].value("interrupted", false)) stopped_records.push_back(std::move(records[slot]));
    else finished.push_back(std::move(records[slot]));
  }
  if (signal) {
    c["interrupted"] = {{"signal", signalName(signal)}, {"finished_trials", finished.size()},
                        {"stopped_trials", stopped_records}, {"not_started_trials", n - started}};
  }
  return finished;
}

}  // namespace

ojson runCampaign(const CampaignOptions& o) {
  const CampaignPlan plan = planCampaign(o);
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t jobs = o.jobs > 0 ? o.jobs : cores;
  std::vector<const TrialPlan*> mine;
  for (const auto& t : plan.all) {
    if (t.index % plan.shard.count == plan.shard.index) mine.push_back(&t);
  }
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out " + o.out_dir + ": cannot create the folder: " + ec.message());
  const std::string sag = selfExe();
  const char* env_exe = std::getenv("SAG_CAMPAIGN_EXE");
  const std::string exe = env_exe && *env_exe ? env_exe : sag;
  // trial.json: a trial kept by --resume ran this executable
  TrialRun run{plan, mine, out, sag, exe, fileFingerprint(exe), std::vector<ojson>(mine.size()), 0.0, o.keep_mcap};
  ProcessPool pool;
  size_t next = 0;
  CampaignProgress progress(plan, mine.size(), o);
  progress.report();
  // SIGINT/SIGTERM (main's StopSignals): forwarded to the running trials, which stop at the end of a tick and write
  // their folders; no new trial starts; campaign.json holds the finished trials and marks the stopped ones.
  int stop = 0;
  std::vector<size_t> stopped;  // the slots running when the signal came
  while (progress.done() < mine.size()) {
    if (!stop && (stop = stopSignal()) != 0) pool.signalAll(stop, stopped);
    if (stop && pool.size() == 0) break;
    while (!stop && next < mine.size() && pool.size() < jobs) run.launch(next++, o.resume, pool, progress);
    if (pool.size() == 0) continue;
    if (const auto ended = pool.poll()) run.finish(ended->slot, ended->status, true, "", ended->wall_s, progress);
  }
  progress.end();
  const double total = progress.elapsed();

  ojson c = campaignHeader(plan, o, mine, sag, static_cast<int>(jobs));
  if (o.resume) c["resumed_trials"] = progress.resumed();  // kept from an earlier run (trial.json), not run again
  std::vector<ojson> finished = keepFinished(run.records, next, stopped, stop, mine.size(), c);
  // Efficiency over the job slots that could be busy (a shard of 3 trials on 8 cores keeps at most 3).
  const int slots = std::max<int>(1, std::min<int>(static_cast<int>(jobs), static_cast<int>(mine.size())));
  addResults(c, std::move(finished), total, slots * total, run.resumed_wall);
  writeOutputs(out, c);
  return c;
}

}  // namespace sag::app
