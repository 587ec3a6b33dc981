#include "control/supervisor.h"

#include <cmath>

#include "common/math.h"

namespace sag::control {

std::string_view toString(SafetyReason r) {
  switch (r) {
    case SafetyReason::None: return "none";
    case SafetyReason::Tilt: return "trunk roll/pitch beyond the fall bound";
    case SafetyReason::Height: return "trunk below the minimum height";
    case SafetyReason::NonFiniteState: return "non-finite state estimate";
    case SafetyReason::NonFiniteCommand: return "non-finite torque command";
  }
  return "unknown";
}

bool Supervisor::check(const RobotState& s, const RobotModel& model, double ground_z) {
  if (tripped()) return true;
  SafetyReason r = SafetyReason::None;
  if (!s.base_pos.allFinite() || !s.q.allFinite() || !s.qd.allFinite() || !s.base_linvel_world.allFinite() ||
      !s.base_angvel_body.allFinite() || !s.base_quat.coeffs().allFinite()) {
    r = SafetyReason::NonFiniteState;
  } else {
    const Eigen::Matrix3d& R = model.baseRotation();
    if (std::fabs(rollOf(R)) > p_.max_tilt_rad || std::fabs(pitchOf(R)) > p_.max_tilt_rad) r = SafetyReason::Tilt;
    else if (s.base_pos.z() - ground_z < p_.min_height_m) r = SafetyReason::Height;
  }
  if (r != SafetyReason::None) {
    reason_ = r;
    trip_time_ = s.time_s;
  }
  return tripped();
}

bool Supervisor::checkCommand(const ActuatorVector& tau) {
  if (!tripped() && !tau.allFinite()) reason_ = SafetyReason::NonFiniteCommand;
  return tripped();
}

void Supervisor::damping(const RobotState& s, ActuatorVector& tau) const {
  tau.setZero();
  for (int j = 0; j < kNumLegJoints; ++j) tau[j] = std::isfinite(s.qd[j]) ? -p_.leg_damping * s.qd[j] : 0.0;
  for (int j = kArmJoint; j < kArmJoint + kNumArmJoints; ++j) {
    tau[j] = std::isfinite(s.qd[j]) ? -p_.arm_damping * s.qd[j] : 0.0;
  }
}

}  // namespace sag::control
