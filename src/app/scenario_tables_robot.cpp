// The robot's computer's tables: locomotion (gait, swing, trunk, legs, foothold, supervisor), the scripted
// commands, the arm, vision and the behaviour (SAG). Units as config/defaults.yaml writes them.
#include <functional>
#include <string>

#include "app/scenario_tables.h"

namespace sag::app {

namespace {
using namespace ranges;
using namespace locomotion;

// A gain vector of the leg joints (the same for each leg) or of the arm joints, into a JointVector.
template <int N>
KeyInfo gainKey(const std::string& key, const char* unit) {
  return {key, unit, std::to_string(N) + " numbers in " + kGain.text(), {}};
}

const ConfigTable<PostureParams>& postureTable() {
  using PP = PostureParams;
  auto legs = [](JointVector PP::*field) {
    return [field](const std::string& key) {
      return [field, key](const Config& c, PP& p) {
        const auto v = c.getVectorInRange(key, 3, kGain);
        for (int l = 0; l < kNumLegs; ++l) (p.*field).segment<3>(3 * l) = Eigen::Vector3d(v[0], v[1], v[2]);
      };
    };
  };
  static const auto t = ConfigTable<PP>()
      .custom(gainKey<3>("posture.leg_kp", "N m/rad"), legs(&PP::kp)("posture.leg_kp"))
      .custom(gainKey<3>("posture.leg_kd", "N m s/rad"), legs(&PP::kd)("posture.leg_kd"))
      .number("posture.gripper_force_n", &PP::gripper_force_n, "N", Range::closed(-235, 235));
  return t;
}

const ConfigTable<control::WholeBodyParams>& wholeBodyTable() {
  using WP = control::WholeBodyParams;
  static const auto t = ConfigTable<WP>().choice(
      "scenario.controller", &WP::kind,
      std::vector<std::pair<std::string, WP::Kind>>{{"posture", WP::Kind::Posture}, {"locomotion", WP::Kind::Locomotion}});
  return t;
}

const ConfigTable<GaitParams>& gaitTable() {
  static const auto t = ConfigTable<GaitParams>()
      .number("locomotion.gait.step_frequency_hz", &GaitParams::step_frequency_hz, "Hz", Range::leftOpen(0, 10))
      .number("locomotion.gait.duty_factor", &GaitParams::duty_factor, "1", Range::open(0.5, 1));  // a walking trot
  return t;
}

const ConfigTable<LocomotionParams>& locomotionTable() {
  static const auto t = ConfigTable<LocomotionParams>()
      .number("locomotion.gait.swing_height_m", [](LocomotionParams& p) -> auto& { return p.swing.height_m; }, "m",
              Range::leftOpen(0, 0.5))
      .number("locomotion.foothold.capture_gain", [](LocomotionParams& p) -> auto& { return p.foothold.capture_gain; },
              "1", Range::closed(0, 10))
      .number("locomotion.foothold.max_step_m", [](LocomotionParams& p) -> auto& { return p.foothold.max_step_m; },
              "m", Range::leftOpen(0, 2));
  return t;
}

const ConfigTable<TrunkParams>& trunkTable() {
  static const auto t = ConfigTable<TrunkParams>()
      .number("locomotion.trunk.kp_lin", &TrunkParams::kp_lin, "N/m", kGain)
      .number("locomotion.trunk.kd_lin", &TrunkParams::kd_lin, "N s/m", kGain)
      .number("locomotion.trunk.kp_ang", &TrunkParams::kp_ang, "N m/rad", kGain)
      .number("locomotion.trunk.kd_ang", &TrunkParams::kd_ang, "N m s/rad", kGain)
      .number("locomotion.trunk.mu", &TrunkParams::mu, "1", Range::leftOpen(0, 2))
      .number("locomotion.trunk.f_min_n", &TrunkParams::f_min, "N", kForce)
      .number("locomotion.trunk.f_max_n", &TrunkParams::f_max, "N", Range::leftOpen(0, kMaxForce))
      .number("locomotion.trunk.wrench_weights", &TrunkParams::Q, "1", Range::closed(0, 1e6))
      .number("locomotion.trunk.force_regularisation", &TrunkParams::R, "1", Range::leftOpen(0, 1e3));
  return t;
}

const ConfigTable<LegParams>& legTable() {
  static const auto t = ConfigTable<LegParams>()
      .number("locomotion.legs.swing_kp", &LegParams::swing_kp, "N/m", kGain)
      .number("locomotion.legs.swing_kd", &LegParams::swing_kd, "N s/m", kGain)
      .number("locomotion.legs.stance_kd", &LegParams::stance_kd, "N m s/rad", kGain);
  return t;
}

// supervisor.<monitor>.enabled/fail for every monitor, and the limits of those that have one.
ConfigTable<control::SupervisorParams> makeSupervisorTable() {
  using control::Monitor;
  using SP = control::SupervisorParams;
  ConfigTable<SP> t;
  t.degrees("locomotion.supervisor.max_tilt_deg", &SP::max_tilt_rad, Range::leftOpen(0, 90))
      .number("locomotion.supervisor.min_height_m", &SP::min_height_m, "m", Range::closed(0, 2));
  for (int i = 0; i < control::kNumMonitors; ++i) {
    const std::string key = "supervisor." + std::string(control::toString(static_cast<Monitor>(i)));
    t.flag(key + ".enabled", [i](SP& p) -> auto& { return p.monitors[i].enabled; })
        .flag(key + ".fail", [i](SP& p) -> auto& { return p.monitors[i].fail; });
  }
  auto limit = [](Monitor m) { return [m](SP& p) -> auto& { return p.monitors[static_cast<int>(m)].limit; }; };
  t.number("supervisor.joint_position.margin_rad", limit(Monitor::JointPosition), "rad", Range::closed(0, 1))
      .number("supervisor.joint_velocity.margin_rad_s", limit(Monitor::JointVelocity), "rad/s", Range::closed(0, 100))
      .number("supervisor.joint_velocity.brake_gain", &SP::velocity_brake_gain, "N m s/rad", Range::closed(0, 1e4))
      .number("supervisor.torque_rate.arm_limit_nm_s", limit(Monitor::TorqueRate), "N m/s", Range::leftOpen(0, 1e7))
      .number("supervisor.torque_rate.leg_limit_nm_s", &SP::leg_torque_rate_limit, "N m/s", Range::closed(0, 1e7))
      .flag("supervisor.torque_rate.enforce", &SP::enforce_torque_rate)
      .number("supervisor.foot_force.limit_n", limit(Monitor::FootForce), "N", Range::leftOpen(0, 1e6))
      .degrees("supervisor.arm_following.limit_deg", limit(Monitor::ArmFollowing), Range::leftOpen(0, 180))
      .number("supervisor.arm_following.min_hold_s", &SP::min_hold_s, "s", Range::closed(0, 10));
  return t;
}

const ConfigTable<control::SupervisorParams>& supervisorTable() {
  static const auto t = makeSupervisorTable();
  return t;
}

const ConfigTable<behavior::ScriptParams>& scriptTable() {
  using behavior::ArmTask;
  using SP = behavior::ScriptParams;
  static const auto t = ConfigTable<SP>()
      .number("locomotion.gait.start_s", &SP::gait_start_s, "s", kTimeOrNever)
      .number("locomotion.gait.stop_s", &SP::gait_stop_s, "s", kTimeOrNever)
      .number("command.start_s", &SP::command_start_s, "s", kTime)
      .degrees("command.yaw_delta_deg", &SP::yaw_delta_rad, Range::closed(-3600, 3600))
      .choice("arm.wrist_mode", &SP::wrist_mode,
              std::vector<std::pair<std::string, arm::WristMode>>{{"joint", arm::WristMode::Joint},
                                                                  {"cartesian", arm::WristMode::Cartesian}})
      .choice("arm.gripper", &SP::gripper_close, std::vector<std::pair<std::string, bool>>{{"open", false}, {"close", true}})
      .choice("arm.task", &SP::arm_task,
              std::vector<std::pair<std::string, ArmTask>>{{"hold", ArmTask::Hold}, {"circle", ArmTask::Circle}})
      .number("arm.circle_radius_m", &SP::circle_radius_m, "m", Range::leftOpen(0, 1))
      .number("arm.circle_period_s", &SP::circle_period_s, "s", kDuration)
      .flag("vision.enabled", &SP::visual_servo)
      .number("vision.start_s", &SP::visual_servo_start_s, "s", kTime);
  return t;
}

const ConfigTable<BaseCommand>& commandTable() {
  static const auto t = ConfigTable<BaseCommand>()
      .number("command.vx", &BaseCommand::vx, "m/s", kSpeed)
      .number("command.vy", &BaseCommand::vy, "m/s", kSpeed)
      .number("command.yaw_rate", &BaseCommand::yaw_rate, "rad/s", kYawRate)
      .number("command.height_m", &BaseCommand::height, "m", Range::leftOpen(0, 2))
      .degrees("command.pitch_deg", &BaseCommand::pitch, Range::closed(-90, 90));
  return t;
}

const ConfigTable<arm::ArmParams>& armTable() {
  using arm::ArmMode;
  using AP = arm::ArmParams;
  static const auto t = ConfigTable<AP>()
      .choice("arm.mode", &AP::mode,
              std::vector<std::pair<std::string, ArmMode>>{{"hold", ArmMode::Hold},
                                                           {"impedance", ArmMode::Impedance},
                                                           {"velocity", ArmMode::Velocity},
                                                           {"full_arm_ibvs", ArmMode::FullArmIbvs}})
      .number("arm.shelbow_kp", [](AP& p) -> auto& { return p.shelbow.kp; }, "N/m", kGain)
      .number("arm.shelbow_kd", [](AP& p) -> auto& { return p.shelbow.kd; }, "N s/m", kGain)
      .number("arm.nullspace_kp", [](AP& p) -> auto& { return p.shelbow.null_kp; }, "N m/rad", kGain)
      .number("arm.nullspace_kd", [](AP& p) -> auto& { return p.shelbow.null_kd; }, "N m s/rad", kGain)
      .number("arm.shelbow_stiff_kp", [](AP& p) -> auto& { return p.shelbow_stiff.kp; }, "N/m", kGain)
      .number("arm.shelbow_stiff_kd", [](AP& p) -> auto& { return p.shelbow_stiff.kd; }, "N s/m", kGain)
      .number("arm.wrist_kpj", [](AP& p) -> auto& { return p.wrist_joint.kpj; }, "N m/rad", kGain)
      .number("arm.wrist_kdj", [](AP& p) -> auto& { return p.wrist_joint.kdj; }, "N m s/rad", kGain)
      .number("arm.wrist_kpc", [](AP& p) -> auto& { return p.wrist_cartesian.kpc; }, "N/m", kGain)
      .number("arm.wrist_kdc", [](AP& p) -> auto& { return p.wrist_cartesian.kdc; }, "N s/m", kGain)
      .number("arm.wrist_k_roll", [](AP& p) -> auto& { return p.wrist_cartesian.k_roll; }, "N m/rad", kGain)
      .number("arm.wrist_d_roll", [](AP& p) -> auto& { return p.wrist_cartesian.d_roll; }, "N m s/rad", kGain)
      .number("arm.velocity_task_gain", [](AP& p) -> auto& { return p.velocity.k_pos; }, "1/s", Range::leftOpen(0, 100))
      .number("arm.grip_force_n", [](AP& p) -> auto& { return p.gripper.grip_force_n; }, "N", Range::leftOpen(0, 235));
  return t;
}

const ConfigTable<KeyStaging>& armStagingTable() {
  static const auto t = ConfigTable<KeyStaging>()
      .choice("arm.hold_posture", &KeyStaging::hold_posture,
              std::vector<std::pair<std::string, std::string>>{{"initial", "initial"}, {"home", "home"}, {"retract", "retract"}})
      .number("vision.hsv_min", &KeyStaging::hsv_min, "1", Range::closed(0, 255))
      .number("vision.hsv_max", &KeyStaging::hsv_max, "1", Range::closed(0, 255));
  return t;
}

const ConfigTable<BehaviourParams>& behaviourTable() {
  using BP = BehaviourParams;
  static const auto t = ConfigTable<BP>()
      .number("arm.wrist_offset_hf", &BP::wrist_offset_hf, "m", Range::closed(-1, 1))
      .choice("behaviour.kind", &BP::kind,
              std::vector<std::pair<std::string, BP::Kind>>{{"script", BP::Kind::Script}, {"tree", BP::Kind::Tree}})
      .text("behaviour.tree", [](BP& p) -> auto& { return p.tree.file; }, "a BT.CPP XML file (relative: to the repository)")
      .text("behaviour.main_tree", [](BP& p) -> auto& { return p.tree.main_tree; }, "a <BehaviorTree> ID (\"\": the file's)")
      .number("behaviour.tick_rate_hz", [](BP& p) -> auto& { return p.tree.tick_rate_hz; }, "Hz", Range::leftOpen(0, 1000));
  return t;
}

const ConfigTable<vision::IbvsParams>& ibvsTable() {
  using IP = vision::IbvsParams;
  static const auto t = ConfigTable<IP>()
      .choice("vision.law", &IP::law,
              std::vector<std::pair<std::string, IP::Law>>{{"paper", IP::Law::Paper}, {"joint_space", IP::Law::JointSpace}})
      .number("vision.lambda", &IP::lambda, "1/s", Range::leftOpen(0, 100))
      .number("vision.max_qd", &IP::max_qd, "rad/s", Range::leftOpen(0, 10))
      .number("vision.lost_timeout_s", &IP::lost_timeout_s, "s", kDuration)
      .flag("vision.compensate_ego_motion", &IP::compensate_ego_motion)
      .number("vision.frame_slack", [](IP& p) -> auto& { return p.frames.slack; }, "frame periods", Range::closed(0, 10))
      .integer("vision.hold_frames", [](IP& p) -> auto& { return p.frames.hold_frames; }, "frames", 0, 1000)
      .number("vision.hold_decay_s", [](IP& p) -> auto& { return p.frames.decay_tau_s; }, "s", Range::leftOpen(0, 10));
  return t;
}

const ConfigTable<vision::PerceptionParams>& perceptionTable() {
  using PP = vision::PerceptionParams;
  static const auto t = ConfigTable<PP>()
      .number("vision.object_radius_m", &PP::object_radius_m, "m", Range::closed(0, 1))
      .number("vision.object_height_m", &PP::object_height_m, "m", Range::closed(0, 10))
      .flag("vision.target_feedforward", &PP::target_feedforward)
      .number("vision.target_bridge_s", &PP::bridge_s, "s", Range::closed(0, 10))
      .number("vision.target_meas_noise_m", [](PP& p) -> auto& { return p.estimator.meas_noise_m; }, "m",
              Range::leftOpen(0, 10))
      .number("vision.occluder_margin_m", [](PP& p) -> auto& { return p.segmentation.occluder_margin_m; }, "m",
              Range::closed(0, 10))
      .choice("vision.detector", &PP::detector,
              std::vector<std::pair<std::string, PP::Detector>>{{"color", PP::Detector::Color},
                                                                {"depth", PP::Detector::Depth}})
      .number("vision.depth.max_range_m", [](PP& p) -> auto& { return p.depth.max_range_m; }, "m",
              Range::leftOpen(0, 20))
      .integer("vision.depth.plane_stride", [](PP& p) -> auto& { return p.depth.plane_stride; }, "px", 1, 64)
      .number("vision.depth.plane_threshold_m", [](PP& p) -> auto& { return p.depth.plane_threshold_m; }, "m",
              Range::leftOpen(0, 1))
      .number("vision.depth.min_plane_extent_m", [](PP& p) -> auto& { return p.depth.min_plane_extent_m; }, "m",
              Range::closed(0, 10))
      .number("vision.depth.cluster_tolerance_m", [](PP& p) -> auto& { return p.depth.cluster_tolerance_m; }, "m",
              Range::leftOpen(0, 1))
      .number("vision.depth.min_colour_fraction", [](PP& p) -> auto& { return p.depth.min_colour_fraction; }, "1",
              Range::closed(0, 1))
      .number("vision.depth.shape_tol", [](PP& p) -> auto& { return p.depth.shape_tol; }, "1", Range::closed(0, 10));
  return t;
}

const ConfigTable<vision::TargetSelectParams>& selectTable() {
  using TS = vision::TargetSelectParams;
  static const auto t = ConfigTable<TS>()
      .number("vision.select.size_ratio_max", &TS::size_ratio_max, "1", Range::closed(1, 100))
      .number("vision.select.gate_m", &TS::gate_m, "m", Range::leftOpen(0, kFar))
      .number("vision.select.gate_speed_mps", &TS::gate_speed_mps, "m/s", Range::closed(0, 100))
      .number("vision.select.memory_s", &TS::memory_s, "s", Range::closed(0, kDay))
      .number("vision.select.same_object_m", &TS::same_object_m, "m", Range::closed(0, kFar))
      .number("vision.select.partial_extent_tol", &TS::partial_extent_tol, "1", Range::closed(-1, 10));
  return t;
}

const ConfigTable<behavior::SagParams>& sagTable() {
  using SP = behavior::SagParams;
  static const auto t = ConfigTable<SP>()
      .integer("sag.confirm_frames", &SP::confirm_frames, "frames", 1, 100)
      .number("sag.lost_after_s", &SP::lost_after_s, "s", kDuration)
      .number("sag.stop_depth_m", &SP::stop_depth_m, "m", Range::leftOpen(0, 10))
      .number("sag.arm_move_s", &SP::arm_move_s, "s", kDuration)
      .number("sag.place_move_s", &SP::place_move_s, "s", kDuration)
      .number("sag.turn_rate_radps", &SP::turn_rate_radps, "rad/s", Range::leftOpen(0, 10))
      .number("sag.heading_gain", &SP::heading_gain, "1/s", Range::leftOpen(0, 100))
      .degrees("sag.aligned_deg", &SP::aligned_rad, Range::leftOpen(0, 180))
      .number("sag.approach_speed_mps", &SP::approach_speed_mps, "m/s", Range::leftOpen(0, 5))
      .number("sag.back_off_speed_mps", &SP::back_off_speed_mps, "m/s", Range::leftOpen(0, 5))
      .number("sag.wrist_speed_mps", &SP::wrist_speed_mps, "m/s", Range::leftOpen(0, 5))
      .integer("sag.attempts", &SP::attempts, "", 1, 100)
      .number("sag.approach_gain", &SP::approach_gain, "1/s", Range::leftOpen(0, 100))
      .number("sag.walk_stop_m", &SP::walk_stop_m, "m", Range::leftOpen(0, kFar))
      .number("sag.grasp_distance_m", &SP::grasp_distance_m, "m", Range::leftOpen(0, 2))
      .number("sag.grasp_speed_mps", &SP::grasp_speed_mps, "m/s", Range::leftOpen(0, 5))
      .number("sag.wrist_pull_back_m", &SP::wrist_pull_back_m, "m", Range::closed(0, 2))
      .number("sag.wrist_above_object_m", &SP::wrist_above_object_m, "m", Range::closed(-2, 2))
      .number("sag.estimate_s", &SP::estimate_s, "s", kDuration)
      .number("sag.place_timeout_s", &SP::place_timeout_s, "s", kDuration)
      .number("sag.settle_s", &SP::settle_s, "s", kTime)
      .number("sag.lean_s", &SP::lean_s, "s", kTime)
      .number("sag.descend_s", &SP::descend_s, "s", kDuration)
      .number("sag.close_s", &SP::close_s, "s", kDuration)
      .number("sag.path.lookahead_m", &SP::path_lookahead_m, "m", Range::leftOpen(0, 5))
      .number("sag.path.max_vy_mps", &SP::path_max_vy_mps, "m/s", Range::leftOpen(0, 5))
      .degrees("sag.path.view_offset_deg", &SP::path_view_offset_rad, Range::closed(0, 180));
  return t;
}

const ConfigTable<navigation::NavigationParams>& navigationTable() {
  using NP = navigation::NavigationParams;
  auto plan = [](double navigation::GridPlannerParams::*m) { return [m](NP& p) -> auto& { return p.planner.*m; }; };
  auto map = [](double navigation::ObstacleMapParams::*m) { return [m](NP& p) -> auto& { return p.map.*m; }; };
  using GP = navigation::GridPlannerParams;
  using MP = navigation::ObstacleMapParams;
  static const auto t = ConfigTable<NP>()
      .flag("navigation.enabled", &NP::enabled)
      .number("navigation.standoff_m", plan(&GP::goal_tolerance_m), "m", Range::leftOpen(0, 10))
      .number("navigation.footprint_radius_m", plan(&GP::footprint_radius_m), "m", Range::leftOpen(0, 5))
      .number("navigation.margin_m", plan(&GP::margin_m), "m", Range::closed(0, 5))
      .number("navigation.escape_m", plan(&GP::escape_m), "m", Range::closed(0, 10))
      .number("navigation.replan_period_s", &NP::replan_period_s, "s", kDuration)
      .integer("navigation.frame_every", &NP::frame_every, "frames", 1, 1000)
      .integer("navigation.pixel_stride", &NP::pixel_stride, "px", 1, 64)
      .number("navigation.self_half_m", &NP::self_half_m, "m", Range::closed(0, 5))
      .number("navigation.map.cell_m", map(&MP::cell_m), "m", Range::leftOpen(0, 1))
      .number("navigation.map.half_size_m", map(&MP::half_size_m), "m", Range::leftOpen(0, 50))
      .number("navigation.map.floor_m", map(&MP::floor_m), "m", Range::closed(0, 5))
      .number("navigation.map.max_height_m", map(&MP::max_height_m), "m", Range::leftOpen(0, 5))
      .number("navigation.map.clear_below_m", map(&MP::clear_below_m), "m", Range::closed(0, 5))
      .number("navigation.map.max_range_m", map(&MP::max_range_m), "m", Range::leftOpen(0, 100));
  return t;
}

const ConfigTable<behavior::SearchParams>& searchTable() {
  using SP = behavior::SearchParams;
  static const auto t = ConfigTable<SP>()
      .number("sag.search.wrist_radius_m", &SP::wrist_radius_m, "m", Range::leftOpen(0, 2))
      .number("sag.search.wrist_height_m", &SP::wrist_height_m, "m", Range::closed(-2, 2))
      .degrees("sag.search.limit_deg", &SP::limit_a_rad, Range::leftOpen(0, 180))  // and limit_b (the loader)
      .number("sag.search.wrist_rate_radps", &SP::wrist_rate_rad_s, "rad/s", Range::leftOpen(0, 10))
      .degrees("sag.search.ee_pitch_deg", &SP::ee_pitch_rad, Range::closed(-90, 90))
      .degrees("sag.search.ee_scan_end_deg", &SP::ee_scan_end_rad, Range::leftOpen(0, 360))
      .number("sag.search.ee_scan_rate_radps", &SP::ee_scan_rate_rad_s, "rad/s", Range::leftOpen(0, 10));
  return t;
}

const ConfigTable<behavior::GraspParams>& graspTable() {
  using GP = behavior::GraspParams;
  static const auto t = ConfigTable<GP>()
      .degrees("sag.grasp.approach_pitch_deg", &GP::approach_pitch_rad, Range::closed(-90, 90))
      .number("sag.grasp.grasp_height_m", &GP::grasp_height_m, "m", Range::closed(-1, 1))
      .number("sag.grasp.pregrasp_back_m", &GP::pregrasp_back_m, "m", Range::closed(0, 1))
      .number("sag.grasp.lift_m", &GP::lift_m, "m", Range::leftOpen(0, 2))
      .number("sag.grasp.object_width_m", &GP::object_width_m, "m", Range::leftOpen(0, 0.085))
      .number("sag.grasp.width_tol_m", &GP::width_tol_m, "m", Range::leftOpen(0, 0.085))
      .flag("sag.grasp.lying", &GP::lying)
      .number("sag.grasp.lying_grasp_height_m", &GP::lying_grasp_height_m, "m", Range::closed(-1, 1));
  return t;
}

const ConfigTable<estimation::EstimationParams>& estimationTable() {
  using EP = estimation::EstimationParams;
  using BP = estimation::BaseEstimatorParams;
  auto base = [](auto BP::*m) { return [m](EP& p) -> auto& { return p.base.*m; }; };
  static const auto t = ConfigTable<EP>()
      .choice("estimation.source", &EP::source,
              std::vector<std::pair<std::string, EP::Source>>{{"ekf", EP::Source::Ekf}, {"truth", EP::Source::Truth}})
      .number("estimation.contact.on_n", [](EP& p) -> auto& { return p.contact.on_n; }, "N", Range::leftOpen(0, 1e4))
      .number("estimation.contact.off_n", [](EP& p) -> auto& { return p.contact.off_n; }, "N", Range::leftOpen(0, 1e4))
      .number("estimation.contact.force_scale_n", [](EP& p) -> auto& { return p.contact.force_scale_n; }, "N",
              Range::leftOpen(0, 1e3))
      .number("estimation.contact.prior.stance", [](EP& p) -> auto& { return p.contact.prior.stance; }, "",
              Range::open(0, 1))
      .number("estimation.contact.prior.swing", [](EP& p) -> auto& { return p.contact.prior.swing; }, "",
              Range::open(0, 1))
      .number("estimation.contact.prior.transition_s", [](EP& p) -> auto& { return p.contact.prior.transition_s; },
              "s", Range::leftOpen(0, 1))
      .number("estimation.ekf.gyro_noise", base(&BP::gyro_noise), "rad/s/sqrt(Hz)", Range::leftOpen(0, 1))
      .number("estimation.ekf.accel_noise", base(&BP::accel_noise), "m/s^2/sqrt(Hz)", Range::leftOpen(0, 10))
      .number("estimation.ekf.gyro_bias_walk", base(&BP::gyro_bias_walk), "rad/s^2/sqrt(Hz)", Range::leftOpen(0, 1))
      .number("estimation.ekf.accel_bias_walk", base(&BP::accel_bias_walk), "m/s^3/sqrt(Hz)", Range::leftOpen(0, 10))
      .number("estimation.ekf.leg_velocity_sigma", base(&BP::leg_velocity_sigma), "m/s", Range::leftOpen(0, 10))
      .number("estimation.ekf.slip_gate", base(&BP::slip_gate), "chi-square", Range::leftOpen(0, 1e6))
      .number("estimation.ekf.slip_sigma", base(&BP::slip_sigma), "m/s", Range::leftOpen(0, 10))
      .number("estimation.ekf.position_walk", base(&BP::position_walk), "m/sqrt(s)", Range::leftOpen(0, 10))
      .number("estimation.ekf.foot_height_sigma", base(&BP::foot_height_sigma), "m", Range::leftOpen(0, 1))
      .flag("estimation.ekf.flat_ground", base(&BP::flat_ground))
      .integer("estimation.ekf.anchor_delay_ticks", base(&BP::anchor_delay_ticks), "ticks", 0, 1000)
      .integer("estimation.ekf.velocity_delay_ticks", base(&BP::velocity_delay_ticks), "ticks", 0, 1000)
      .number("estimation.ekf.init_gyro_bias_sigma", base(&BP::init_gyro_bias_sigma), "rad/s", Range::leftOpen(0, 1))
      .number("estimation.ekf.init_accel_bias_sigma", base(&BP::init_accel_bias_sigma), "m/s^2",
              Range::leftOpen(0, 10));
  return t;
}

// Every robot table with the struct it fills, in the order they are read (the order of the errors).
// The keys with one number per arm joint, base to tool: as many as the robot's arm has (s.robot.robot, set first),
// into the arm's slots (an empty one: 0).
using ArmReader = std::function<void(const Config&, Scenario&)>;
template <class Slots>
ArmReader armKey(const std::string& key, const Range& range, Slots slots) {
  return [key, range, slots](const Config& c, Scenario& s) {
    const RobotDescription& robot = s.robot.robot;
    const int n = static_cast<int>(robot.arm_joints.size());
    const auto v = c.getVectorInRange(key, n, range);
    const auto q = robot.armSlots(v);
    for (int j = 0; j < kNumArmJoints; ++j) slots(s, j) = q[j];
  };
}
KeyInfo armKeyInfo(const std::string& key, const char* unit, const Range& range) {
  return {key, unit, "one number per arm joint (robot.yaml arm.joints) in " + range.text(), {}};
}

const ConfigTable<Scenario>& armJointTable() {
  static const auto t = ConfigTable<Scenario>()
      .custom(armKeyInfo("robot.arm_joints", "rad", kJointRad),
              armKey("robot.arm_joints", kJointRad, [](Scenario& s, int j) -> double& { return s.sim.q_init[kArmJoint + j]; }))
      .custom({"robot.arm_posture", "", "\"\" (robot.arm_joints) or a posture of the robot (robot.yaml arm.postures)", {}},
              [](const Config& c, Scenario& s) {
                const std::string key = "robot.arm_posture", name = c.getString(key);
                if (name.empty()) return;
                const RobotDescription& robot = s.robot.robot;
                const auto it = robot.postures.find(name);
                if (it == robot.postures.end()) {
                  std::string list;
                  for (const auto& [n, q] : robot.postures) list += (list.empty() ? "" : ", ") + n;
                  throw InputError(c.origin(key) + ": key '" + key + "': robot " + robot.name + " has no posture '" +
                                   name + "' (" + robot.file + " arm.postures: " + list + ")");
                }
                // Both in the scenario or on the command line: which one was meant is unknown.
                const std::string joints = c.origin("robot.arm_joints");
                if (joints.rfind(c.schemaPath(), 0) != 0 && joints.rfind(robot.file, 0) != 0) {
                  throw InputError(c.origin(key) + ": key '" + key + "': robot.arm_joints is set too (" + joints +
                                   "): give one of them");
                }
                const auto q = robot.armSlots(it->second);
                for (int j = 0; j < kNumArmJoints; ++j) s.sim.q_init[kArmJoint + j] = q[j];
              })
      .custom(armKeyInfo("posture.arm_kp", "N m/rad", kGain),
              armKey("posture.arm_kp", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.posture.kp[kArmJoint + j]; }))
      .custom(armKeyInfo("posture.arm_kd", "N m s/rad", kGain),
              armKey("posture.arm_kd", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.posture.kd[kArmJoint + j]; }))
      .custom(armKeyInfo("arm.full_arm_kpj", "N m/rad", kGain),
              armKey("arm.full_arm_kpj", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.arm.full_arm.kp[j]; }))
      .custom(armKeyInfo("arm.full_arm_kdj", "N m s/rad", kGain),
              armKey("arm.full_arm_kdj", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.arm.full_arm.kd[j]; }))
      .custom(armKeyInfo("arm.velocity_kpj", "N m/rad", kGain),
              armKey("arm.velocity_kpj", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.arm.velocity.kp[j]; }))
      .custom(armKeyInfo("arm.velocity_kdj", "N m s/rad", kGain),
              armKey("arm.velocity_kdj", kGain, [](Scenario& s, int j) -> double& { return s.robot.wbc.arm.velocity.kd[j]; }));
  return t;
}

template <class F>
void visitRobotTables(Scenario& s, KeyStaging& staged, F&& f) {
  RobotParams& r = s.robot;
  LocomotionParams& loc = r.wbc.locomotion;
  f(wholeBodyTable(), r.wbc);
  f(postureTable(), r.wbc.posture);
  f(estimationTable(), r.estimation);
  f(gaitTable(), loc.gait);
  f(locomotionTable(), loc);
  f(scriptTable(), r.behaviour.script);
  f(trunkTable(), loc.trunk);
  f(legTable(), loc.legs);
  f(supervisorTable(), r.wbc.supervisor);
  f(commandTable(), r.behaviour.script.command);
  f(armTable(), r.wbc.arm);
  f(armStagingTable(), staged);
  f(behaviourTable(), r.behaviour);
  f(ibvsTable(), r.wbc.ibvs);
  f(perceptionTable(), r.perception);
  f(selectTable(), r.perception.select);
  f(sagTable(), r.behaviour.tree.sag);
  f(searchTable(), r.behaviour.tree.sag.search);
  f(graspTable(), r.behaviour.tree.sag.grasp);
  f(navigationTable(), r.navigation);
  f(armJointTable(), s);
}
}  // namespace

void bindRobotTables(const Config& c, Scenario& s, KeyStaging& staged) {
  visitRobotTables(s, staged, [&](const auto& table, auto& params) { table.bind(c, params); });
}

void robotTableKeys(std::vector<KeyInfo>& out) {
  Scenario s;
  KeyStaging staged;
  visitRobotTables(s, staged, [&](const auto& table, auto&) {
    for (auto& k : table.keys()) out.push_back(std::move(k));
  });
}

}  // namespace sag::app
