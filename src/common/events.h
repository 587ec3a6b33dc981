// Events of a run (gait start/stop, visual servo on, object seen/lost, behaviour-tree transitions,
// supervisor trip): fixed-size records in a fixed-capacity queue, so that emitting one inside the 1 kHz tick
// allocates nothing. The runner drains the queue every tick into events.jsonl.
#pragma once

#include <array>
#include <cstdio>
#include <cstring>

namespace sag {

struct Event {
  static constexpr int kTextSize = 96;
  double t_s = 0;
  char what[32] = "";          // event name, e.g. "gait_start", "bt"
  char detail[kTextSize] = ""; // free text (truncated to fit)
  // Behaviour-tree transitions ("bt"): the node's path and its statuses before and after.
  char node[64] = "";
  char from[10] = "", to[10] = "";
};

class EventQueue {
 public:
  static constexpr int kCapacity = 256;
  // Copies the strings (truncated to fit); an overflowing event is counted, not stored.
  void push(double t_s, const char* what, const char* detail = "") {
    if (n_ == kCapacity) {
      ++overflow_;
      return;
    }
    Event& e = q_[n_++];
    e.t_s = t_s;
    std::snprintf(e.what, sizeof(e.what), "%s", what);
    std::snprintf(e.detail, sizeof(e.detail), "%s", detail);
    e.node[0] = '\0';
  }
  // A behaviour-tree node transition.
  void pushTransition(double t_s, const char* node, const char* from, const char* to) {
    if (n_ == kCapacity) {
      ++overflow_;
      return;
    }
    Event& e = q_[n_++];
    e.t_s = t_s;
    std::snprintf(e.what, sizeof(e.what), "bt");
    e.detail[0] = '\0';
    std::snprintf(e.node, sizeof(e.node), "%s", node);
    std::snprintf(e.from, sizeof(e.from), "%s", from);
    std::snprintf(e.to, sizeof(e.to), "%s", to);
  }
  int size() const { return n_; }
  const Event& operator[](int i) const { return q_[i]; }
  void clear() { n_ = 0; }
  long overflowed() const { return overflow_; }

 private:
  std::array<Event, kCapacity> q_{};
  int n_ = 0;
  long overflow_ = 0;
};

}  // namespace sag
