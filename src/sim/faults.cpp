#include "sim/faults.h"

#include <cmath>

namespace sag::sim {

const ActuatorVector& ActuatorFaults::apply(double t, const ActuatorVector& tau) {
  // Transport delay: ring_[k % size] holds the command of tick k.
  const int n = static_cast<int>(ring_.size());
  if (sent_ == 0) {
    for (auto& r : ring_) r = tau;  // no older command: the first one stands for them
  }
  ring_[sent_ % n] = tau;
  const long from = sent_ - p_.delay_ticks;
  out_ = ring_[(from < 0 ? 0 : from) % n];
  ++sent_;
  if (p_.weak_actuator >= 0) out_[p_.weak_actuator] *= p_.weak_scale;
  if (p_.limp_actuator >= 0 && t + 1e-9 >= p_.limp_start_s) out_[p_.limp_actuator] = 0;
  return out_;
}

}  // namespace sag::sim
