// Named Gen3 postures (facts 2.7, MuJoCo Menagerie keyframes), J1..J7 [rad].
//   home:    the arm reaches forward, links away from the base (paper Sec. III-A: Search starts here);
//   retract: folded over the base, the default posture after a grasp (paper Sec. III-C).
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "robot/model/robot_layout.h"

namespace sag::arm {

using ArmPosture = std::array<double, kNumArmJoints>;

inline constexpr ArmPosture kHomePosture = {0.0, 0.2618, 3.1416, -2.2689, 0.0, 0.9599, 1.5708};
inline constexpr ArmPosture kRetractPosture = {0.0, -0.3491, 3.1416, -2.5482, 0.0, -0.8727, 1.5708};

inline std::optional<ArmPosture> namedPosture(std::string_view name) {
  if (name == "home") return kHomePosture;
  if (name == "retract") return kRetractPosture;
  return std::nullopt;
}

}  // namespace sag::arm
