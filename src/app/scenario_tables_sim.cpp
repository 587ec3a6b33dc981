// The simulation's tables: the scene and the robot's initial state, the camera sensor, the faults, the people,
// the outputs, the success criteria and the fall rule. Units as config/defaults.yaml writes them.
#include <climits>
#include <functional>
#include <string>

#include "app/scenario_tables.h"

namespace sag::app {

namespace {
using namespace ranges;

constexpr int kMaxTicks = 86400000;  // a day at 1 kHz

// The leg joints (the same for each leg), the arm's or the fingers' opening, into the initial JointVector.
ConfigTable<SimSetup>::Reader initialJoints(const std::string& key, int first, int n, int repeat, const Range& range) {
  return [=](const Config& c, SimSetup& s) {
    const auto v = c.getVectorInRange(key, n, range);
    for (int r = 0; r < repeat; ++r) {
      for (int j = 0; j < n; ++j) s.q_init[first + r * n + j] = v[j];
    }
  };
}

const ConfigTable<SimSetup>& simTable() {
  using S = SimSetup;
  const std::string list = "a list (config/defaults.yaml)";
  static const auto t = ConfigTable<S>()
      .text("scenario.scene", &S::scene_path, "an MJCF scene file (relative: to the repository)")
      .number("scenario.duration_s", &S::duration_s, "s", kDuration)
      .integer("scenario.seed", &S::seed, "", 0, INT_MAX)
      .number("robot.base_position", &S::base_position, "m", kPosition)
      .degrees("robot.base_yaw_deg", &S::base_yaw_rad, kAngleDeg)
      .custom({"robot.leg_joints", "rad", "3 numbers in " + kJointRad.text(), {}},
              initialJoints("robot.leg_joints", kLegJoint, 3, kNumLegs, kJointRad))
      .custom({"robot.gripper_opening_m", "m", "[0, 0.0425]", {}}, [](const Config& c, S& s) {
        s.q_init.segment<2>(kGripperJoint).setConstant(c.getInRange("robot.gripper_opening_m", Range::closed(0, 0.0425)));
      })
      .number("objects.stool_position", &S::stool_xy, "m", kPosition)
      .number("objects.bottle_position", &S::bottle_position, "m", kPosition)
      .number("objects.stool2_position", &S::stool2_xy, "m", kPosition)
      .flag("scene.generate", [](S& s) -> auto& { return s.room.enabled; })
      .choice("scene.category", &S::room_category,
              std::vector<std::pair<std::string, std::string>>{{"any", "any"}, {"open", "open"}, {"obstacle", "obstacle"},
                                                               {"clutter", "clutter"}, {"lying", "lying"},
                                                               {"distractor", "distractor"}, {"light", "light"}})
      .number("scene.distance_m", [](S& s) -> auto& { return s.room.distance_m; }, "m", Range::closed(1.0, 5.0))
      .number("scene.start_clearance_m", [](S& s) -> auto& { return s.room.start_clearance_m; }, "m",
              Range::closed(0.8, 3.0))
      .choice("objects.target", &S::target_kind,
              std::vector<std::pair<std::string, std::string>>{{"bottle", "bottle"}, {"can", "can"}, {"box", "box"}})
      .number("objects.target_size_m", [](S& s) -> auto& { return s.room.target.size_m; }, "m",
              Range::closed(0.03, 0.30))
      .number("objects.target_rgba", [](S& s) -> auto& { return s.room.target.rgba; }, "", Range::closed(0, 1))
      .number("objects.target_mass_kg", [](S& s) -> auto& { return s.room.target.mass_kg; }, "kg",
              Range::closed(0.05, 1.5))
      .flag("objects.distractor_enabled", &S::distractor_enabled)
      .number("objects.distractor_position", &S::distractor_position, "m", kPosition)
      .custom({"objects.moves", "", "a list of {start_s, duration_s, to: [x, y, z], lift_m}", {}},
              [](const Config& c, S& s) { s.object_moves = parseObjectMoves(c, "objects.moves"); })
      .flag("camera.enabled", &S::camera_enabled)
      .integer("camera.width", &S::camera_width, "px", 1, 1280)
      .integer("camera.height", &S::camera_height, "px", 1, 720)
      .integer("camera.render_threads", &S::camera_render_threads, "", 0, 4)
      .flag("camera.textures", &S::camera_textures)
      .number("fall.min_base_height_m", &S::fall_min_height_m, "m", Range::closed(0, 10))
      .number("fall.max_tilt_deg", &S::fall_max_tilt_deg, "deg", Range::leftOpen(0, 180))
      .custom({"pushes", "", "a list of {body or site, force: [fx, fy, fz], start_s, duration_s}", {}},
              [](const Config& c, S& s) { s.pushes = parsePushes(c, "pushes"); });
  return t;
}

const ConfigTable<sim::CameraSensorParams>& cameraSensorTable() {
  using C = sim::CameraSensorParams;
  static const auto t = ConfigTable<C>()
      .number("camera.rate_hz", &C::rate_hz, "Hz", Range::leftOpen(0, 1000))
      .number("camera.latency_s", &C::latency_s, "s", Range::closed(0, 10))
      .number("camera.depth_noise_scale", &C::noise_scale, "1", Range::closed(0, 100))
      .number("camera.drop_probability", &C::drop_probability, "1", Range::closed(0, 1))
      .number("faults.camera.drop_probability", &C::fault_drop_probability, "1", Range::closed(0, 0.5))
      .number("faults.camera.latency_s", &C::fault_latency_s, "s", Range::closed(0, 0.15))
      .number("faults.camera.depth_hole_fraction", &C::hole_fraction, "1", Range::closed(0, 0.5))
      .integer("faults.camera.depth_hole_radius_px", &C::hole_radius_px, "px", 0, 50);
  return t;
}

ConfigTable<sim::SensorFaultParams> makeStateFaultTable() {
  using F = sim::SensorFaultParams;
  ConfigTable<F> t;
  t.flag("faults.state.noise", &F::noise)
      .number("faults.state.gyro_sigma_radps", &F::gyro_sigma_radps, "rad/s", Range::closed(0, 1))
      .number("faults.state.accel_sigma_mps2", &F::accel_sigma_mps2, "m/s^2", Range::closed(0, 10))
      .number("faults.state.q_sigma_rad", &F::q_sigma_rad, "rad", Range::closed(0, 0.1))
      .number("faults.state.qd_sigma_radps", &F::qd_sigma_radps, "rad/s", Range::closed(0, 1))
      .number("faults.state.tau_sigma_nm", &F::tau_sigma_nm, "N m", Range::closed(0, 100))
      .number("faults.state.gyro_bias_radps", &F::gyro_bias_radps, "rad/s", Range::closed(-1, 1))
      .number("faults.state.accel_bias_mps2", &F::accel_bias_mps2, "m/s^2", Range::closed(-2, 2))
      .number("faults.state.q_bias_rad", &F::q_bias_rad, "rad", Range::closed(-0.1, 0.1))
      .number("faults.state.qd_bias_radps", &F::qd_bias_radps, "rad/s", Range::closed(-1, 1))
      .number("faults.state.tau_bias_nm", &F::tau_bias_nm, "N m", Range::closed(-100, 100))
      .number("faults.state.stuck_start_s", &F::stuck_start_s, "s", kTime)
      .integer("faults.state.stuck_ticks", &F::stuck_ticks, "ticks", 0, kMaxTicks)
      .number("faults.state.dropout_start_s", &F::dropout_start_s, "s", kTime)
      .integer("faults.state.dropout_ticks", &F::dropout_ticks, "ticks", 0, kMaxTicks);
  return t;
}

// The fault keys that name a part of the robot: read against the scenario's robot (s.robot.robot, set first).
using Part = std::function<void(const Config&, Scenario&)>;
Part sensorChannel(const std::string& key, sim::SensorChannel sim::SensorFaultParams::*field) {
  return [key, field](const Config& c, Scenario& s) {
    const std::string name = c.getString(key);
    if (!sim::parseSensorChannel(name, s.robot.robot, s.sim.faults.state.*field)) {
      throw InputError(c.origin(key) + ": key '" + key + "': expected none, all, imu, gyro, accelerometer, torques or "
                       "a joint of robot " + s.robot.robot.name + " (" + s.robot.robot.jointName(0) + " .. " +
                       s.robot.robot.jointName(kNumJoints - 1) + "), got '" + name + "'");
    }
  };
}
Part actuatorName(const std::string& key, int sim::ActuatorFaultParams::*field) {
  return [key, field](const Config& c, Scenario& s) {
    const std::string name = c.getString(key);
    int& out = s.sim.faults.actuator.*field;
    out = -1;
    if (name == "none") return;
    std::string list;
    for (int a = 0; a < kNumActuators; ++a) {
      const std::string& joint = s.robot.robot.motorName(a);
      if (name == joint) out = a;
      list += (list.empty() ? "" : ", ") + joint;
    }
    if (out < 0) {
      throw InputError(c.origin(key) + ": key '" + key + "': expected none or a motor of robot " +
                       s.robot.robot.name + " (" + list + "), got '" + name + "'");
    }
  };
}

const ConfigTable<Scenario>& robotPartTable() {
  const std::string channel = "none, all, imu, gyro, accelerometer, torques or a joint name of the robot (robot.yaml)";
  const std::string actuator = "none or a joint name of the robot (its motor), or the gripper's actuator";
  static const auto t = ConfigTable<Scenario>()
      .custom({"robot.name", "", "a robot of robots/ (read first, scenario.cpp)", {}}, [](const Config&, Scenario&) {})
      .custom({"faults.state.stuck_channel", "", channel, {}}, sensorChannel("faults.state.stuck_channel", &sim::SensorFaultParams::stuck))
      .custom({"faults.state.dropout_channel", "", channel, {}}, sensorChannel("faults.state.dropout_channel", &sim::SensorFaultParams::dropout))
      .custom({"faults.actuator.scale_joint", "", actuator, {}}, actuatorName("faults.actuator.scale_joint", &sim::ActuatorFaultParams::weak_actuator))
      .custom({"faults.actuator.limp_joint", "", actuator, {}}, actuatorName("faults.actuator.limp_joint", &sim::ActuatorFaultParams::limp_actuator))
      .custom({"faults.world.slip_leg", "", "none or a leg name of the robot (robot.yaml legs)", {}}, [](const Config& c, Scenario& s) {
        const std::string key = "faults.world.slip_leg", name = c.getString(key);
        int& leg = s.sim.faults.slip_leg;
        leg = -1;
        std::string list;
        for (int l = 0; l < kNumLegs; ++l) {
          leg = name == s.robot.robot.legName(l) ? l : leg;
          list += ", " + s.robot.robot.legName(l);
        }
        if (leg < 0 && name != "none") {
          throw InputError(c.origin(key) + ": key '" + key + "': expected none" + list + ", got '" + name + "'");
        }
      });
  return t;
}

const ConfigTable<sim::SensorFaultParams>& stateFaultTable() {
  static const auto t = makeStateFaultTable();
  return t;
}

const ConfigTable<sim::ModelMismatch>& modelFaultTable() {
  using M = sim::ModelMismatch;
  static const auto t = ConfigTable<M>()
      .number("faults.model.trunk_mass_scale", &M::trunk_mass_scale, "1", Range::closed(0.5, 2))
      .number("faults.model.trunk_inertia_scale", &M::trunk_inertia_scale, "1", Range::closed(0.5, 2))
      .number("faults.model.com_offset_m", &M::com_offset_m, "m", Range::closed(-0.1, 0.1))
      .number("faults.model.arm_payload_kg", &M::arm_payload_kg, "kg", Range::closed(0, 4))
      .number("faults.model.leg_mass_scale", &M::leg_mass_scale, "1", Range::closed(0.5, 2));
  return t;
}

const ConfigTable<sim::ActuatorFaultParams>& actuatorFaultTable() {
  using A = sim::ActuatorFaultParams;
  static const auto t = ConfigTable<A>()
      .integer("faults.actuator.delay_ticks", &A::delay_ticks, "ticks", 0, A::kMaxDelayTicks)
      .number("faults.actuator.scale", &A::weak_scale, "1", Range::closed(0, 2))
      .number("faults.actuator.limp_start_s", &A::limp_start_s, "s", kTime);
  return t;
}

const ConfigTable<FaultSetup>& worldFaultTable() {
  static const auto t = ConfigTable<FaultSetup>()
      .custom({"faults.world.kicks", "", "a list of {start_s, delta_v_mps: [x, y, z], window_s}", {}},
              [](const Config& c, FaultSetup& f) { f.kicks = parseKicks(c, "faults.world.kicks"); })
      .custom({"faults.world.floor_friction", "1", "0 (the scene's) or [0.1, 2]", {}}, [](const Config& c, FaultSetup& f) {
        const std::string key = "faults.world.floor_friction";
        const double mu = c.getInRange(key, Range::closed(0, 2));
        if (mu != 0 && mu < 0.1) {
          throw InputError(c.origin(key) + ": key '" + key + "': expected 0 (the scene's) or a number in [0.1, 2], got " +
                           numberText(mu));
        }
        f.floor_friction = mu;
      })
      .number("faults.world.slip_friction", &FaultSetup::slip_friction, "1", Range::closed(0.01, 2))
      .number("faults.world.slip_start_s", &FaultSetup::slip_start_s, "s", kTime)
      .number("faults.imu.step_s", &FaultSetup::imu_step_s, "s", Range::closed(-1, 86400))
      .number("faults.imu.gyro_step_radps", &FaultSetup::imu_step_gyro_radps, "rad/s", Range::closed(-1, 1))
      .number("faults.imu.accel_step_mps2", &FaultSetup::imu_step_accel_mps2, "m/s^2", Range::closed(-10, 10));
  return t;
}

const ConfigTable<SimSetup>& sensorTable() {
  using S = SimSetup;
  using J = sim::JointSensorParams;
  auto joints = [](double J::*member) { return [member](S& s) -> double& { return s.joint_sensors.*member; }; };
  static const auto t = ConfigTable<S>()
      .custom({"sensors.imu", "", "ideal, tactical or consumer", {}}, [](const Config& c, S& s) {
        const std::string key = "sensors.imu", name = c.getString(key);
        sim::ImuModelParams::Profile p;
        if (!sim::parseImuProfile(name, p)) {
          throw InputError(c.origin(key) + ": key '" + key + "': expected ideal, tactical or consumer, got '" + name + "'");
        }
        s.imu = sim::imuProfile(p);
      })
      .flag("sensors.joints.enabled", [](S& s) -> bool& { return s.joint_sensors.enabled; })
      .number("sensors.joints.encoder_lsb_rad", joints(&J::encoder_lsb_rad), "rad", Range::leftOpen(0, 0.01))
      .number("sensors.joints.velocity_cutoff_hz", joints(&J::velocity_cutoff_hz), "Hz", Range::closed(0, 1000))
      .number("sensors.joints.leg_torque_noise_nm", joints(&J::leg_torque_noise_nm), "N m", Range::closed(0, 100))
      .number("sensors.joints.leg_torque_offset_sigma_nm", joints(&J::leg_torque_offset_sigma_nm), "N m",
              Range::closed(0, 100))
      .number("sensors.joints.arm_torque_noise_nm", joints(&J::arm_torque_noise_nm), "N m", Range::closed(0, 10))
      .number("sensors.joints.arm_torque_offset_sigma_nm", joints(&J::arm_torque_offset_sigma_nm), "N m",
              Range::closed(0, 10));
  return t;
}

const ConfigTable<KeyStaging>& peopleTable() {
  using K = KeyStaging;
  auto push = [](auto member) { return [member](K& k) -> auto& { return k.person_push.*member; }; };
  auto first = [](auto member) { return [member](K& k) -> auto& { return k.first_throw.*member; }; };
  using P = sim::SpringPush;
  using T = sim::Throw;
  static const auto t = ConfigTable<K>()
      .text("person_push.site", push(&P::site), "a site of the robot's model")
      .number("person_push.move_s", push(&P::move_s), "s", kDuration)
      .number("person_push.hold_s", push(&P::hold_s), "s", kTime)
      .number("person_push.reach_s", push(&P::reach_s), "s", kDuration)
      .number("person_push.stiffness", push(&P::stiffness), "N/m", Range::leftOpen(0, 1e6))
      .number("person_push.damping", push(&P::damping), "N s/m", Range::closed(0, 1e5))
      .number("person_push.distance_m", &K::person_push_distance_m, "m", Range::closed(0, 2))
      .custom({"people", "", "a list of people (config/defaults.yaml)", {}},
              [](const Config& c, K& k) { k.people = parsePeople(c, "people", k.person_push, k.person_push_distance_m); })
      .integer("throws.count", &K::throw_count, "", 0, 100)
      .number("throws.start_s", first(&T::start_s), "s", kTime)
      .number("throws.interval_s", &K::throw_interval_s, "s", kDuration)
      .text("throws.from", first(&T::from), "a person's name")
      .text("throws.to", first(&T::to), "another person's name")
      .number("throws.apex_m", first(&T::apex_m), "m", Range::leftOpen(0, 10))
      .number("throws.speed_scale", first(&T::speed_scale), "1", Range::leftOpen(0, 10))
      .number("throws.windup_s", first(&T::windup_s), "s", Range::leftOpen(0, 10))
      .flag("throws.caught", first(&T::caught));
  return t;
}

const ConfigTable<OutputSetup>& outputTable() {
  using O = OutputSetup;
  using Words = std::vector<std::pair<std::string, std::string>>;
  Words presets;
  for (const char* p : sim::VideoWriter::kPresets) presets.emplace_back(p, p);
  static const auto t = ConfigTable<O>()
      .flag("video.enabled", &O::video_enabled)
      .number("video.fps", &O::video_fps, "Hz", Range::leftOpen(0, 240))
      .flag("video.render_thread", &O::video_thread)
      .choice("video.preset", &O::video_preset, presets)
      .integer("video.width", &O::video_width, "px", 1, 1280)  // even: the loader rounds down (H.264)
      .integer("video.height", &O::video_height, "px", 1, 720)
      .number("video.distance_m", &O::view_distance_m, "m", Range::leftOpen(0, kFar))
      .number("video.azimuth_deg", &O::view_azimuth_deg, "deg", kAngleDeg)
      .number("video.elevation_deg", &O::view_elevation_deg, "deg", Range::closed(-90, 90))
      .number("log.rate_hz", &O::log_rate_hz, "Hz", Range::leftOpen(0, 1000))
      .flag("record.mcap.enabled", &O::mcap_enabled)
      .number("record.mcap.state_rate_hz", &O::mcap_state_rate_hz, "Hz", Range::leftOpen(0, 1000))
      .number("record.mcap.tf_rate_hz", &O::mcap_tf_rate_hz, "Hz", Range::leftOpen(0, 1000))
      .number("record.mcap.scene_rate_hz", &O::mcap_scene_rate_hz, "Hz", Range::leftOpen(0, 1000))
      .integer("record.mcap.camera_every", &O::mcap_camera_every, "1", 0, 1000)
      .flag("record.mcap.depth", &O::mcap_depth)
      .integer("record.mcap.depth_every", &O::mcap_depth_every, "1", 1, 1000)
      .choice("record.mcap.color_format", &O::mcap_color_format, Words{{"jpeg", "jpeg"}, {"png", "png"}})
      .integer("record.mcap.jpeg_quality", &O::mcap_jpeg_quality, "1", 1, 100)
      .integer("record.mcap.png_level", &O::mcap_png_level, "1", 0, 9)
      .choice("record.mcap.compression", &O::mcap_compression,
              std::vector<std::pair<std::string, mcap::Compression>>{{"zstd", mcap::Compression::Zstd},
                                                                     {"lz4", mcap::Compression::Lz4},
                                                                     {"none", mcap::Compression::None}})
      .integer("record.mcap.chunk_kb", &O::mcap_chunk_kb, "KiB", 1, 65536);
  return t;
}

const ConfigTable<Criteria>& successTable() {
  using C = Criteria;
  std::string checks;
  for (const char* n : kCheckNames) checks += (checks.empty() ? "" : ", ") + std::string(n);
  static const auto t = ConfigTable<C>()
      .number("vision.metrics_start_s", &C::vision_metrics_start_s, "s", kTime)
      .custom({"success.checks", "", "a list of: " + checks, {std::begin(kCheckNames), std::end(kCheckNames)}},
              [](const Config& c, C& crit) { crit.checks = parseChecks(c, "success.checks"); })
      .number("success.max_drift_m", &C::max_drift_m, "m", Range::leftOpen(0, kFar))
      .number("success.speed_tolerance_rel", &C::speed_tolerance_rel, "1", Range::leftOpen(0, 10))
      .number("success.heading_tolerance_deg", &C::heading_tolerance_deg, "deg", Range::leftOpen(0, 360))
      .number("success.stiffness_tolerance_rel", &C::stiffness_tolerance_rel, "1", Range::leftOpen(0, 10))
      .number("success.max_wrist_error_mm", &C::max_wrist_error_mm, "mm", Range::leftOpen(0, 1e5))
      .number("success.max_time_to_center_s", &C::max_time_to_center_s, "s", kDuration)
      .number("success.max_recenter_time_s", &C::max_recenter_time_s, "s", kDuration)
      .number("success.max_feature_err", &C::max_feature_err, "1", Range::leftOpen(0, 10))
      .number("success.max_base_height_error_m", &C::max_base_height_error_m, "m", Range::leftOpen(0, 10))
      .number("success.max_tilt_deg", &C::max_tilt_deg, "deg", Range::leftOpen(0, 180))
      .number("success.settle_s", &C::settle_s, "s", kTime)
      .number("success.min_lift_m", &C::min_lift_m, "m", Range::leftOpen(0, kFar))
      .number("success.hold_s", &C::hold_s, "s", kDuration)
      .number("success.pad_contact_n", &C::pad_contact_n, "N", Range::leftOpen(0, 1000));
  return t;
}

const ConfigTable<Scenario>& scenarioTable() {
  static const auto t = ConfigTable<Scenario>().text("scenario.description", &Scenario::description, "one line of text");
  return t;
}

template <class F>
void visitSimTables(Scenario& s, KeyStaging& staged, F&& f) {
  f(scenarioTable(), s);
  f(simTable(), s.sim);
  f(cameraSensorTable(), s.sim.camera_sensor);
  f(sensorTable(), s.sim);
  f(stateFaultTable(), s.sim.faults.state);
  f(modelFaultTable(), s.sim.faults.model);
  f(actuatorFaultTable(), s.sim.faults.actuator);
  f(worldFaultTable(), s.sim.faults);
  f(robotPartTable(), s);
  f(peopleTable(), staged);
  f(outputTable(), s.outputs);
  f(successTable(), s.success);
}
}  // namespace

void bindSimTables(const Config& c, Scenario& s, KeyStaging& staged) {
  visitSimTables(s, staged, [&](const auto& table, auto& params) { table.bind(c, params); });
}

void simTableKeys(std::vector<KeyInfo>& out) {
  Scenario s;
  KeyStaging staged;
  visitSimTables(s, staged, [&](const auto& table, auto&) {
    for (auto& k : table.keys()) out.push_back(std::move(k));
  });
}

}  // namespace sag::app
