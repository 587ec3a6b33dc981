// `sag campaign`: the trials run as child processes, a few at a time, with progress, resume and interruption.
#include "app/campaign.h"
#include "app/campaign_detail.h"
#include "app/run_summary.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "app/interrupt.h"
#include "app/scenario.h"

extern char** environ;

namespace sag::app {

using namespace campaign_detail;

ojson runCampaign(const CampaignOptions& o) {
  const CampaignPlan plan = planCampaign(o);
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = o.jobs > 0 ? o.jobs : cores;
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
  const std::string exe_id = fileFingerprint(exe);  // trial.json: a trial kept by --resume ran this executable

  using Clock = std::chrono::steady_clock;
  struct Running {
    size_t slot;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::vector<ojson> records(mine.size());
  const auto t0 = Clock::now();
  size_t next = 0, done = 0, resumed = 0;
  double resumed_wall = 0;
  int ok = 0;
  // --compare: done and ok per configuration, and the trials per configuration in this shard.
  const size_t n_configs = std::max<size_t>(1, plan.configs.size());
  std::vector<int> c_done(n_configs, 0), c_ok(n_configs, 0);
  const size_t c_total = mine.size() / n_configs;
  // On a terminal, one line redrawn at each trial; otherwise (a log file) a line a minute at most.
  const bool tty = isatty(STDERR_FILENO);
  const bool progress = o.progress;
  double last_line = 0;
  auto report = [&] {
    if (!progress) return;
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    if (!tty && (done == 0 || el - last_line < o.log_every_s)) return;
    last_line = el;
    const size_t ran = done - resumed;  // the ETA from the trials run now
    const std::string eta = ran > 0 ? ", eta " + etaText(el / ran * (mine.size() - done)) : "";
    const std::string kept_text = resumed > 0 ? ", " + std::to_string(resumed) + " resumed" : "";
    std::string per;  // e.g. " (impedance 3/10 2 ok, velocity 4/10 4 ok)"
    for (size_t k = 0; k < plan.configs.size(); ++k) {
      per += (k ? ", " : " (") + plan.configs[k].value + " " + std::to_string(c_done[k]) + "/" +
             std::to_string(c_total) + " " + std::to_string(c_ok[k]) + " ok";
    }
    if (!per.empty()) per += ")";
    std::fprintf(stderr, tty ? "\r[campaign] %zu/%zu done, %d ok%s%s%s   " : "[campaign] %zu/%zu done, %d ok%s%s%s\n",
                 done, mine.size(), ok, per.c_str(), kept_text.c_str(), eta.c_str());
    std::fflush(stderr);
  };
  auto count = [&](size_t slot) {
    const TrialPlan& t = *mine[slot];
    ++done;
    const bool success = records[slot]["success"].get<bool>();
    if (success) ++ok;
    if (t.config >= 0) {
      ++c_done[t.config];
      if (success) ++c_ok[t.config];
    }
    report();
  };
  auto finish = [&](size_t slot, int status, bool spawned, const std::string& err, double wall) {
    const TrialPlan& t = *mine[slot];
    records[slot] = trialRecord(t, plan.randomize, t.config >= 0 ? plan.configs[t.config].set : std::string(),
                                rerunCommand(sag, plan.scenario, t), out / t.dir, status, spawned, err, wall);
    if (spawned) {
      const ojson keep = {{"campaign_id", plan.id}, {"executable", exe}, {"executable_fnv1a", exe_id},
                          {"record", records[slot]}};
      // Written aside and renamed: a campaign killed meanwhile leaves no torn record.
      const fs::path tmp = out / t.dir / "trial.json.tmp";
      std::ofstream(tmp) << keep.dump(2) << "\n";
      std::error_code rename_ec;
      fs::rename(tmp, out / t.dir / "trial.json", rename_ec);
    }
    count(slot);
  };
  // --resume: the record of a finished trial of this very campaign, trial and executable, or null.
  auto kept = [&](const TrialPlan& t) -> ojson {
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
  };
  report();
  // SIGINT/SIGTERM (main's StopSignals): forwarded to the running trials, which stop at the end of a tick and write
  // their folders; no new trial starts; campaign.json holds the finished trials and marks the stopped ones.
  int stop = 0;
  std::vector<size_t> stopped;  // the slots running when the signal came
  while (done < mine.size()) {
    if (!stop && (stop = stopSignal()) != 0) {
      for (const auto& [pid, r] : running) {
        kill(pid, stop);
        stopped.push_back(r.slot);
      }
    }
    if (stop && running.empty()) break;
    while (!stop && next < mine.size() && static_cast<int>(running.size()) < jobs) {
      const size_t slot = next++;
      const TrialPlan& t = *mine[slot];
      const fs::path dir = out / t.dir;
      if (o.resume) {
        ojson r = kept(t);
        if (!r.is_null()) {
          if (r.contains("wall_time_s") && r["wall_time_s"].is_number()) resumed_wall += r["wall_time_s"].get<double>();
          records[slot] = std::move(r);
          ++resumed;
          count(slot);
          continue;
        }
      }
      fs::remove_all(dir, ec);  // a trial folder of an earlier campaign in the same place
      fs::create_directories(dir, ec);
      std::vector<std::string> args{exe, "run", plan.scenario, "--out", dir.string(),
                                    "--seed", std::to_string(t.seed), "--no-video", "--no-plots"};
      for (const auto& s : t.sets) {
        args.push_back("--set");
        args.push_back(s);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      const std::string log = (dir / "run.log").string();
      posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
      posix_spawn_file_actions_addclose(&fa, STDIN_FILENO);
      pid_t pid = 0;
      const auto start = Clock::now();
      const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) {
        finish(slot, 0, false, exe + ": " + std::strerror(rc), 0.0);
        continue;
      }
      running[pid] = {slot, start};
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);  // polled, so that a signal is seen within 50 ms
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("sag campaign: waitpid: ") + std::strerror(errno));
    }
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
    const size_t slot = it->second.slot;
    running.erase(it);
    finish(slot, status, true, "", wall);
  }
  if (progress && tty) std::fprintf(stderr, "\n");
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();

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
  if (o.resume) c["resumed_trials"] = resumed;  // kept from an earlier run (trial.json), not run again
  // Stopped by a signal: the statistics are those of the trials that finished; the stopped ones (their folders
  // hold what they reached) and the number never started are listed apart.
  std::vector<ojson> finished;
  ojson stopped_records = ojson::array();
  for (size_t slot = 0; slot < next; ++slot) {
    const bool was_stopped = std::find(stopped.begin(), stopped.end(), slot) != stopped.end();
    if (was_stopped && records[slot].value("interrupted", false)) stopped_records.push_back(std::move(records[slot]));
    else finished.push_back(std::move(records[slot]));
  }
  if (stop) {
    c["interrupted"] = {{"signal", signalName(stop)}, {"finished_trials", finished.size()},
                        {"stopped_trials", stopped_records}, {"not_started_trials", mine.size() - next}};
  }
  // Efficiency over the job slots that could be busy (a shard of 3 trials on 8 cores keeps at most 3).
  const int slots = std::max<int>(1, std::min<int>(jobs, static_cast<int>(mine.size())));
  addResults(c, std::move(finished), total, slots * total, resumed_wall);
  writeOutputs(out, c);
  return c;
}


}  // namespace sag::app
