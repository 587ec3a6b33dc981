// RunMcap: the run's run.mcap observer. The physics thread samples each tick at the record.mcap.* rates into a
// fixed ring (the record and the bodies' poses; each frame the robot received, with its depth) and returns; a
// thread of its own turns them into messages (app/mcap_channels.h), encodes the images and writes the file. The
// physics thread waits only when the ring is full (waitedS()). Everything goes through one FIFO, so the file is
// the same, byte for byte, whatever the threads' timing. A failure to write (a full disk) ends the recording,
// not the run: close() then says why.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "app/mcap_channels.h"
#include "app/simulation.h"

namespace sag::app {

class RunMcap {
 public:
  // Opens path and writes the channels; throws std::runtime_error (or InputError: a schema file) if it cannot.
  RunMcap(const Scenario& s, const mjModel* m, const std::string& path);
  ~RunMcap();
  RunMcap(const RunMcap&) = delete;
  RunMcap& operator=(const RunMcap&) = delete;

  // After each step: its record, the world's data, and the frame delivered at this step (the simulation keeps a
  // copy of each, with depth: Simulation::keepFrames(true, true)).
  void onTick(const Simulation& sim);
  void event(double t_s, const std::string& json_line);  // a line of events.jsonl, as it is written
  // Writes what is queued and the file's summary; false when the recording failed (error() says why).
  bool close();
  const std::string& error() const { return error_; }
  const std::map<std::string, long>& counts() const { return counts_; }  // per topic, after close()
  double waitedS() const { return waited_s_; }  // the physics thread's waits for a free slot [s]
  double writeMs() const { return write_ms_; }  // the recording thread's busy time [ms]

 private:
  enum class Kind { Tick, Frame, Event };
  void worker();
  bool waitFor(const std::size_t& used, std::size_t capacity, std::unique_lock<std::mutex>& lock);
  void push(Kind k);

  std::unique_ptr<McapChannels> channels_;
  long every_state_, every_tf_, every_scene_;
  int camera_every_;
  bool depth_;
  int depth_every_;
  long tick_ = 0, frames_seen_ = 0;
  std::vector<McapTick> ticks_;    // ring
  std::vector<McapFrame> frames_;  // ring
  std::size_t tick_head_ = 0, tick_used_ = 0, frame_head_ = 0, frame_used_ = 0;
  std::vector<Kind> order_;        // ring of what comes next, capacity ticks + frames + events
  std::size_t order_head_ = 0, order_used_ = 0;
  std::vector<std::pair<double, std::string>> events_;  // queued events (rare; strings)
  std::size_t events_used_ = 0;
  std::mutex mu_;
  std::condition_variable work_cv_, free_cv_;
  bool stop_ = false, failed_ = false, closed_ = false;
  std::string error_;
  std::map<std::string, long> counts_;
  double waited_s_ = 0, write_ms_ = 0;
  std::thread thread_;
};

}  // namespace sag::app
