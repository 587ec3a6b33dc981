// The robot's joints, by name and in the controller's order. Sim and controllers look joints, actuators
// and sensors up by these names; nothing is indexed by position in a model file.
#pragma once

#include <array>
#include <string_view>

namespace sag {

inline constexpr int kNumLegs = 4;
inline constexpr int kNumLegJoints = 12;
inline constexpr int kNumArmJoints = 7;
inline constexpr int kNumShelbowJoints = 4;  // J1-J4: shoulder and elbow (paper, Sec. II-D)
inline constexpr int kNumWristJoints = 3;    // J5-J7
inline constexpr int kNumGripperJoints = 2;
inline constexpr int kNumJoints = kNumLegJoints + kNumArmJoints + kNumGripperJoints;  // 21
inline constexpr int kNumDofs = 6 + kNumJoints;                                        // 27

// Generalized velocity u = [v_b (world), w_b (world), qd_legs, qd_arm, qd_gripper] (paper, eq. 1).
inline constexpr int kBaseDof = 0;
inline constexpr int kLegDof = 6;
inline constexpr int kArmDof = kLegDof + kNumLegJoints;   // 18
inline constexpr int kWristDof = kArmDof + kNumShelbowJoints;  // 22
inline constexpr int kGripperDof = kArmDof + kNumArmJoints;    // 25

// Joint index (0..20) of the first joint of each group in the joint vectors q, qd, tau.
inline constexpr int kLegJoint = 0;
inline constexpr int kArmJoint = kNumLegJoints;
inline constexpr int kGripperJoint = kNumLegJoints + kNumArmJoints;

inline constexpr std::array<std::string_view, kNumLegs> kLegNames = {"LF", "RF", "LH", "RH"};
inline constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "LF_HAA", "LF_HFE", "LF_KFE", "RF_HAA", "RF_HFE", "RF_KFE",
    "LH_HAA", "LH_HFE", "LH_KFE", "RH_HAA", "RH_HFE", "RH_KFE",
    "J1",     "J2",     "J3",     "J4",     "J5",     "J6",     "J7",
    "finger_left", "finger_right"};
// Actuated inputs: one motor per leg/arm joint, one tendon motor for the gripper.
inline constexpr int kNumActuators = kNumLegJoints + kNumArmJoints + 1;
inline constexpr std::array<std::string_view, kNumActuators> kActuatorNames = {
    "LF_HAA", "LF_HFE", "LF_KFE", "RF_HAA", "RF_HFE", "RF_KFE",
    "LH_HAA", "LH_HFE", "LH_KFE", "RH_HAA", "RH_HFE", "RH_KFE",
    "J1",     "J2",     "J3",     "J4",     "J5",     "J6",     "J7", "gripper"};
inline constexpr int kGripperActuator = kNumActuators - 1;

inline constexpr std::array<std::string_view, kNumLegs> kFootSites = {"LF_foot", "RF_foot", "LH_foot",
                                                                     "RH_foot"};
inline constexpr std::array<std::string_view, kNumGripperJoints> kPadGeoms = {"pad_left", "pad_right"};
inline constexpr const char* kBaseBody = "trunk";
inline constexpr const char* kBaseJoint = "base";
inline constexpr const char* kWristSite = "wrist";
inline constexpr const char* kTcpSite = "tcp";
inline constexpr const char* kFlangeSite = "flange";
inline constexpr const char* kArmBaseBody = "gen3_base_link";
inline constexpr const char* kCameraName = "eye_in_hand";

}  // namespace sag
