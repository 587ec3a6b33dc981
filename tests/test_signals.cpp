// SIGINT and SIGTERM during `sag run` and `sag campaign`, for real: the sag binary is started in a process group of
// its own, stopped by a signal once its run has started, and its folder is checked: summary.json with
// "interrupted": true, the signal and the simulated time reached, log.csv's last row complete, the video playable
// (ffprobe), the plots written, the documented exit code (130 / 143).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/spawn.h"
#include "sim/video_writer.h"
#include "support/scratch.h"

extern char** environ;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// A child in its own process group (so that a signal to the group is what a Ctrl-C on a terminal sends), stdout
// and stderr into `log`. `env`: extra NAME=value entries.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, const std::vector<std::string>& env = {}) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<std::string> e = env;
  for (char** p = environ; *p; ++p) e.emplace_back(*p);
  std::vector<char*> envp;
  for (auto& s : e) envp.push_back(s.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Polls `ready` every 50 ms for at most `timeout_s`.
bool waitFor(const std::function<bool()>& ready, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return ready();
}

struct Exit {
  bool exited = false;  // false: still running after the timeout (then killed), or killed by a signal
  int code = -1;
  int signal = 0;
  double seconds = 0;  // from the call to the exit
};

// Waits (bounded) for `pid`; every `repeat_s` (> 0) sends `repeat_sig` to `repeat_target` again while
// `keep_sending()` holds (a second, third... Ctrl-C while the folder is written). SIGKILLs the group on timeout.
Exit waitExit(pid_t pid, double timeout_s, int repeat_sig = 0, pid_t repeat_target = 0, double repeat_s = 0,
              const std::function<bool()>& keep_sending = {}) {
  Exit e;
  const auto t0 = Clock::now();
  auto last = t0;
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    const auto now = Clock::now();
    if (now - t0 > std::chrono::duration<double>(timeout_s)) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      e.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      return e;
    }
    if (repeat_sig && now - last > std::chrono::duration<double>(repeat_s) && keep_sending && keep_sending()) {
      kill(repeat_target, repeat_sig);
      last = now;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  e.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  e.exited = WIFEXITED(status);
  e.code = e.exited ? WEXITSTATUS(status) : -1;
  e.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return e;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool nonEmpty(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec) && fs::file_size(p, ec) > 0;
}

// log.csv has reached the file with about a simulated second of rows (~870 bytes a row, 100 rows a second): the
// run is well under way (the log is written through a buffer, so its size grows in steps).
bool runUnderWay(const fs::path& out) {
  std::error_code ec;
  return fs::exists(out / "log.csv", ec) && fs::file_size(out / "log.csv", ec) > 80000;
}

std::string capture(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  pclose(p);
  return out;
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "sag_test_signals" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

// The checks of a run folder written after a signal.
void expectCompleteInterruptedFolder(const fs::path& out, const std::string& signal, double duration, bool video) {
  std::ifstream in(out / "summary.json");
  ASSERT_TRUE(in) << "no summary.json in " << out;
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(in));
  EXPECT_TRUE(j["interrupted"].get<bool>()) << j.dump(2);
  EXPECT_EQ(j["signal"], signal);
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_FALSE(j["success"].get<bool>());
  const double t = j["sim_time_s"].get<double>();
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, duration);
  EXPECT_FALSE(fs::exists(out / "summary.json.tmp"));

  // log.csv: every row complete (as many columns as the header), the last one ended by a newline.
  const std::string log = readFile(out / "log.csv");
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back(), '\n');
  const std::string header = log.substr(0, log.find('\n'));
  const size_t end = log.size() - 1, start = log.rfind('\n', end - 1) + 1;
  const std::string last = log.substr(start, end - start);
  EXPECT_NE(last, header) << "no data row";
  EXPECT_EQ(std::count(last.begin(), last.end(), ','), std::count(header.begin(), header.end(), ','))
      << "last row: " << last;
  // The last row is at most one log period (0.01 s) before the time reached.
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), t, 0.0115);

  // events.jsonl: the interruption, then the end.
  const std::string events = readFile(out / "events.jsonl");
  EXPECT_NE(events.find("\"event\":\"interrupted\""), std::string::npos);
  const size_t e_start = events.rfind('\n', events.size() - 2) + 1;
  const auto end_event = nlohmann::json::parse(events.substr(e_start));
  EXPECT_EQ(end_event["event"], "end");

  // Plots, each listed one written.
  ASSERT_TRUE(j["plots"].is_array());
  EXPECT_GE(j["plots"].size(), 3u) << j["plots"].dump() << "\nthe run's output:\n" << readFile(out.string() + ".log")
                                   << "\nplots.log:\n" << readFile(out / "plots.log");
  for (const auto& p : j["plots"]) EXPECT_TRUE(nonEmpty(out / p.get<std::string>())) << p;

  if (!video) return;
  // The video: ffmpeg finished the file (the summary says so) and ffprobe decodes frames of a positive duration.
  EXPECT_EQ(j["video"], "video.mp4");
  const std::string probe = capture("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                    "stream=nb_read_frames,duration -of json '" + (out / "video.mp4").string() + "'");
  nlohmann::json pj;
  ASSERT_NO_THROW(pj = nlohmann::json::parse(probe)) << probe;
  ASSERT_EQ(pj["streams"].size(), 1u) << probe;
  const auto& st = pj["streams"][0];
  const int frames = std::stoi(st["nb_read_frames"].get<std::string>());
  const double secs = std::stod(st["duration"].get<std::string>());
  EXPECT_GT(frames, 0) << probe;
  EXPECT_GT(secs, 0.0) << probe;
  // 30 frames per simulated second: the video covers the run up to the signal.
  EXPECT_NEAR(secs, t, 0.1) << probe;
  std::printf("[ signals  ] sim time reached %.3f s, video %d frames, %.3f s\n", t, frames, secs);
}

// The helpers a stopped run still needs (gnuplot's shell, ffmpeg) start in a group of their own with SIGINT and
// SIGTERM blocked: a stop signal that reaches one anyway (sent to the run's group in the instant before the
// child left it) stays pending instead of killing it. Without the blocked mask the shell below dies of its own
// SIGINT (status: signalled), and its group check fails without SETPGROUP (exit 3).
TEST(HelperProcess, StartsInItsOwnGroupAndOutlivesTheStopSignals) {
  const char* argv[] = {"sh", "-c",
                        "read -r pid comm state ppid pgrp rest < /proc/$$/stat; [ \"$pgrp\" = \"$$\" ] || exit 3; "
                        "kill -INT $$; kill -TERM $$; exit 7",
                        nullptr};
  pid_t pid = -1;
  ASSERT_EQ(sag::spawnHelper(&pid, "/bin/sh", const_cast<char* const*>(argv), nullptr), 0);
  const int status = sag::waitHelper(pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the helper was killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

// The check for gnuplot and ffmpeg runs no shell (a shell in the run's group dies of a repeated Ctrl-C: a run
// without plots, "gnuplot not found"); it finds what posix_spawnp would run.
TEST(HelperProcess, OnPathFindsExecutablesWithoutAShell) {
  EXPECT_TRUE(sag::onPath("sh"));
  EXPECT_FALSE(sag::onPath("sag-no-such-tool"));
  EXPECT_FALSE(sag::onPath(""));
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  const fs::path dir = sag::test::scratchDir();
  const fs::path tool = dir / "sag-test-tool";
  std::ofstream(tool) << "#!/bin/sh\n";
  fs::permissions(tool, fs::perms::owner_read | fs::perms::owner_write);
  setenv("PATH", ("/nonexistent::" + dir.string()).c_str(), 1);
  EXPECT_FALSE(sag::onPath("sag-test-tool")) << "not executable";
  fs::permissions(tool, fs::perms::owner_all);
  EXPECT_TRUE(sag::onPath("sag-test-tool"));
  setenv("PATH", saved.c_str(), 1);
  fs::remove_all(dir);
}

// ffmpeg itself: SIGINT and SIGTERM sent straight to it do not end the file (ffmpeg would stop reading and exit
// 255, and close() would report a failed video); the file ends when the pipe closes.
TEST(HelperProcess, FfmpegFinishesTheVideoThoughItWasSentStopSignals) {
  const fs::path dir = sag::test::scratchDir();
  sag::sim::VideoWriter vw;
  std::string err;
  if (!vw.open((dir / "v.mp4").string(), 64, 48, 25.0, &err)) GTEST_SKIP() << err;
  ASSERT_GT(vw.ffmpegPid(), 0);
  ASSERT_EQ(::kill(vw.ffmpegPid(), SIGINT), 0);
  ASSERT_EQ(::kill(vw.ffmpegPid(), SIGTERM), 0);
  std::vector<uint8_t> frame(64 * 48 * 3);
  for (int i = 0; i < 25; ++i) {
    std::fill(frame.begin(), frame.end(), static_cast<uint8_t>(i * 9));
    vw.write(frame);
    std::this_thread::sleep_for(std::chrono::milliseconds(4));  // ffmpeg has time to act on a signal it received
  }
  EXPECT_EQ(vw.framesWritten(), 25);
  EXPECT_TRUE(vw.close()) << "ffmpeg's log: " << vw.logPath();
  const fs::path video = dir / "v.mp4";
  EXPECT_TRUE(fs::exists(video) && fs::file_size(video) > 0) << video;
  fs::remove_all(dir);
}

}  // namespace

// `kill PID`: the run stops at the end of the tick, writes the whole folder and exits 143. A second SIGTERM while
// it writes is ignored.
TEST(Signals, SigtermStopsARunWithItsFolderComplete) {
  const fs::path out = freshDir("sigterm_run");
  const double duration = 30;
  const pid_t pid = spawn({SAG_BINARY, "run", "trot-in-place", "--duration", "30", "--out", out.string()},
                          out.string() + ".log");
  ASSERT_GT(pid, 0);
  const bool started = waitFor([&] { return runUnderWay(out); }, 240);
  if (!started) kill(-pid, SIGKILL);
  ASSERT_TRUE(started) << readFile(out.string() + ".log");
  const auto t0 = Clock::now();
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  const Exit e = waitExit(pid, 120, SIGTERM, pid, 0.3, [&] { return !fs::exists(out / "summary.json"); });
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("[ signals  ] SIGTERM to exit: %.2f s\n", seconds);
  ASSERT_TRUE(e.exited) << "signal " << e.signal << "\n" << readFile(out.string() + ".log");
  EXPECT_EQ(e.code, 143) << readFile(out.string() + ".log");
  EXPECT_NE(readFile(out.string() + ".log").find("INTERRUPTED (SIGTERM)"), std::string::npos);
  expectCompleteInterruptedFolder(out, "SIGTERM", duration, true);
}

// Ctrl-C on a terminal: SIGINT to the whole foreground process group (sag and, were it in the group, ffmpeg and
// gnuplot), pressed again and again while the folder is written. Exit 130, the folder complete, the video playable.
TEST(Signals, CtrlCToTheProcessGroupStopsARunWithItsFolderComplete) {
  const fs::path out = freshDir("sigint_run");
  const double duration = 30;
  const pid_t pid = spawn({SAG_BINARY, "run", "trot-in-place", "--duration", "30", "--out", out.string()},
                          out.string() + ".log");
  ASSERT_GT(pid, 0);
  const bool started = waitFor([&] { return runUnderWay(out); }, 240);
  if (!started) kill(-pid, SIGKILL);
  ASSERT_TRUE(started) << readFile(out.string() + ".log");
  const auto t0 = Clock::now();
  ASSERT_EQ(kill(-pid, SIGINT), 0);
  const Exit e = waitExit(pid, 120, SIGINT, -pid, 0.2, [&] { return !fs::exists(out / "summary.json"); });
  std::printf("[ signals  ] SIGINT to exit: %.2f s\n", std::chrono::duration<double>(Clock::now() - t0).count());
  ASSERT_TRUE(e.exited) << "signal " << e.signal << "\n" << readFile(out.string() + ".log");
  EXPECT_EQ(e.code, 130) << readFile(out.string() + ".log");
  expectCompleteInterruptedFolder(out, "SIGINT", duration, true);
}

// `kill CAMPAIGN_PID`: forwarded to the running trials (each stops and writes its folder), no new trial starts,
// campaign.json holds the finished trials and marks the stopped ones and those never started; exit 143.
TEST(Signals, SigtermToACampaignStopsItsTrialsAndWritesCampaignJson) {
  const fs::path dir = freshDir("sigterm_campaign");
  // Trial 0 (seed 100) is short, the others long: trial 0 finishes, 1 and 2 run when the signal comes, 3 waits.
  const fs::path wrapper = dir.string() + "_trial.sh";
  std::ofstream(wrapper) << "#!/bin/sh\n"
                         << "case \" $* \" in *\" --seed 100 \"*) d=0.3 ;; *) d=60 ;; esac\n"
                         << "exec " << SAG_BINARY << " \"$@\" --duration $d\n";
  fs::permissions(wrapper, fs::perms::owner_all);
  const pid_t pid = spawn({SAG_BINARY, "campaign", "stand", "--trials", "4", "--jobs", "2", "--seed", "100", "--out",
                           dir.string()},
                          dir.string() + ".log", {"SAG_CAMPAIGN_EXE=" + wrapper.string()});
  ASSERT_GT(pid, 0);
  const bool running = waitFor(
      [&] {
        return fs::exists(dir / "trial-0000" / "summary.json") && nonEmpty(dir / "trial-0001" / "log.csv") &&
               nonEmpty(dir / "trial-0002" / "log.csv");
      },
      240);
  if (!running) kill(-pid, SIGKILL);
  ASSERT_TRUE(running) << readFile(dir.string() + ".log");
  const auto t0 = Clock::now();
  ASSERT_EQ(kill(pid, SIGTERM), 0);  // the campaign only: it forwards
  const Exit e = waitExit(pid, 120);
  std::printf("[ signals  ] campaign: SIGTERM to exit: %.2f s\n",
              std::chrono::duration<double>(Clock::now() - t0).count());
  ASSERT_TRUE(e.exited) << "signal " << e.signal;
  EXPECT_EQ(e.code, 143) << readFile(dir.string() + ".log");

  std::ifstream in(dir / "campaign.json");
  ASSERT_TRUE(in);
  const auto c = nlohmann::json::parse(in);
  ASSERT_TRUE(c.contains("interrupted")) << c.dump(2);
  const auto& i = c["interrupted"];
  EXPECT_EQ(i["signal"], "SIGTERM");
  EXPECT_EQ(i["finished_trials"], 1);
  EXPECT_EQ(i["not_started_trials"], 1);
  ASSERT_EQ(i["stopped_trials"].size(), 2u) << i.dump(2);
  for (const auto& t : i["stopped_trials"]) {
    EXPECT_TRUE(t["interrupted"].get<bool>());
    EXPECT_EQ(t["exit_code"], 143) << t.dump(2);
    EXPECT_EQ(t["failure"].get<std::string>().rfind("interrupted: SIGTERM at t = ", 0), 0u) << t.dump(2);
    const auto s = nlohmann::json::parse(std::ifstream(dir / t["dir"].get<std::string>() / "summary.json"));
    EXPECT_TRUE(s["interrupted"].get<bool>());
    EXPECT_GT(s["sim_time_s"].get<double>(), 0.0);
  }
  EXPECT_EQ(i["stopped_trials"][0]["dir"], "trial-0001");
  EXPECT_EQ(i["stopped_trials"][1]["dir"], "trial-0002");
  // The statistics are those of the finished trial.
  ASSERT_EQ(c["trials"].size(), 1u);
  EXPECT_EQ(c["trials"][0]["dir"], "trial-0000");
  EXPECT_EQ(c["completed_trials"], 1);
  EXPECT_FALSE(fs::exists(dir / "trial-0003"));
  EXPECT_NE(readFile(dir / "campaign.md").find("**Interrupted by SIGTERM**: 1 trial(s) finished"), std::string::npos);
  // A stopped shard is not merged.
  std::string merge = capture(std::string(SAG_BINARY) + " campaign-merge " + dir.string() + " --out " +
                              (dir.string() + "_merged") + " 2>&1; echo exit=$?");
  EXPECT_NE(merge.find("stopped by SIGTERM"), std::string::npos) << merge;
  EXPECT_NE(merge.find("exit=2"), std::string::npos) << merge;
}
