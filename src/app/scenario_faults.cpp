// The faults of a scenario (keys faults.*, sim/faults.h): YAML to FaultSetup and the camera's fault parameters,
// each key in its stated range (config/defaults.yaml), and the summary's "faults" block.
#include <cmath>

#include "app/scenario.h"

namespace sag::app {

namespace {
using namespace ranges;

constexpr int kMaxTicks = 86400000;  // a day at 1 kHz

Eigen::Vector3d vec3(const Config& c, const std::string& key, const Range& range) {
  const auto v = c.getVectorInRange(key, 3, range);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

sim::StateChannel channel(const Config& c, const std::string& key) {
  sim::StateChannel ch;
  const std::string name = c.getString(key);
  if (!sim::parseStateChannel(name, ch)) {
    throw InputError(c.origin(key) + ": key '" + key + "': expected none, all, base_orientation, " +
                     "base_angular_velocity, base_linear_velocity or a joint name (LF_HAA .. RH_KFE, J1 .. J7, " +
                     "finger_left, finger_right), got '" + name + "'");
  }
  return ch;
}

// An actuator by name (kActuatorNames), "none": -1.
int actuator(const Config& c, const std::string& key) {
  const std::string name = c.getString(key);
  if (name == "none") return -1;
  std::string list;
  for (int a = 0; a < kNumActuators; ++a) {
    if (name == kActuatorNames[a]) return a;
    list += std::string(list.empty() ? "" : ", ") + std::string(kActuatorNames[a]);
  }
  throw InputError(c.origin(key) + ": key '" + key + "': expected none or an actuator (" + list + "), got '" + name +
                   "'");
}

std::vector<sim::Kick> parseKicks(const Config& c) {
  const std::string key = "faults.world.kicks";
  const YAML::Node& node = c.getNode(key);
  if (!node.IsSequence()) {
    throw InputError(c.origin(key) + ": key '" + key + "': expected a list of {start_s, delta_v_mps: [x, y, z]}");
  }
  std::vector<sim::Kick> out;
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node& k = node[i];
    const std::string where = c.origin(key) + ": key '" + key + "[" + std::to_string(i) + "]'";
    auto in = [&](double v, const Range& r, const std::string& field) {
      if (!r.contains(v)) {
        throw InputError(where + ": " + field + ": expected a number in " + r.text() + ", got " + numberText(v));
      }
      return v;
    };
    try {
      if (!k.IsMap() || !k["start_s"] || !k["delta_v_mps"] || k.size() != (k["window_s"] ? 3u : 2u)) {
        throw InputError(where + ": expected exactly {start_s, delta_v_mps: [x, y, z]} and optionally window_s");
      }
      sim::Kick kick;
      kick.start_s = in(k["start_s"].as<double>(), kTime, "start_s");
      const auto dv = k["delta_v_mps"].as<std::vector<double>>();
      if (dv.size() != 3) throw InputError(where + ": delta_v_mps: expected 3 numbers [m/s], world frame");
      for (int j = 0; j < 3; ++j) kick.delta_v_mps[j] = in(dv[j], Range::closed(-5, 5), "delta_v_mps[" + std::to_string(j) + "]");
      if (k["window_s"]) kick.window_s = in(k["window_s"].as<double>(), Range::leftOpen(0, 1), "window_s");
      out.push_back(kick);
    } catch (const YAML::Exception&) {
      throw InputError(where + ": expected {start_s: s, delta_v_mps: [x, y, z], window_s: s}");
    }
  }
  return out;
}

nlohmann::json vecJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string channelName(const sim::StateChannel& ch) {
  using K = sim::StateChannel::Kind;
  switch (ch.kind) {
    case K::None: return "none";
    case K::All: return "all";
    case K::BaseOrientation: return "base_orientation";
    case K::BaseAngularVelocity: return "base_angular_velocity";
    case K::BaseLinearVelocity: return "base_linear_velocity";
    case K::Joint: return std::string(kJointNames[ch.joint]);
  }
  return "none";
}
}  // namespace

void loadFaults(const Config& c, SimSetup& sim) {
  FaultSetup& f = sim.faults;
  sim::StateFaultParams& st = f.state;
  st.noise = c.getBool("faults.state.noise");
  st.orientation_sigma_rad = c.getInRange("faults.state.orientation_sigma_rad", Range::closed(0, 0.1));
  st.angvel_sigma_radps = c.getInRange("faults.state.angvel_sigma_radps", Range::closed(0, 1));
  st.linvel_sigma_mps = c.getInRange("faults.state.linvel_sigma_mps", Range::closed(0, 1));
  st.q_sigma_rad = c.getInRange("faults.state.q_sigma_rad", Range::closed(0, 0.1));
  st.qd_sigma_radps = c.getInRange("faults.state.qd_sigma_radps", Range::closed(0, 1));
  st.orientation_bias_rad = vec3(c, "faults.state.orientation_bias_rad", Range::closed(-0.2, 0.2));
  st.angvel_bias_radps = vec3(c, "faults.state.angvel_bias_radps", Range::closed(-1, 1));
  st.linvel_bias_mps = vec3(c, "faults.state.linvel_bias_mps", Range::closed(-1, 1));
  st.q_bias_rad = c.getInRange("faults.state.q_bias_rad", Range::closed(-0.1, 0.1));
  st.qd_bias_radps = c.getInRange("faults.state.qd_bias_radps", Range::closed(-1, 1));
  st.stuck = channel(c, "faults.state.stuck_channel");
  st.stuck_start_s = c.getInRange("faults.state.stuck_start_s", kTime);
  st.stuck_ticks = c.getIntInRange("faults.state.stuck_ticks", 0, kMaxTicks);
  st.dropout = channel(c, "faults.state.dropout_channel");
  st.dropout_start_s = c.getInRange("faults.state.dropout_start_s", kTime);
  st.dropout_ticks = c.getIntInRange("faults.state.dropout_ticks", 0, kMaxTicks);
  st.seed = sim.seed;

  sim::ModelMismatch& mm = f.model;
  mm.trunk_mass_scale = c.getInRange("faults.model.trunk_mass_scale", Range::closed(0.5, 2));
  mm.trunk_inertia_scale = c.getInRange("faults.model.trunk_inertia_scale", Range::closed(0.5, 2));
  mm.com_offset_m = vec3(c, "faults.model.com_offset_m", Range::closed(-0.1, 0.1));
  mm.arm_payload_kg = c.getInRange("faults.model.arm_payload_kg", Range::closed(0, 4));
  mm.leg_mass_scale = c.getInRange("faults.model.leg_mass_scale", Range::closed(0.5, 2));

  sim::ActuatorFaultParams& act = f.actuator;
  act.delay_ticks = c.getIntInRange("faults.actuator.delay_ticks", 0, sim::ActuatorFaultParams::kMaxDelayTicks);
  act.weak_actuator = actuator(c, "faults.actuator.scale_joint");
  act.weak_scale = c.getInRange("faults.actuator.scale", Range::closed(0, 2));
  act.limp_actuator = actuator(c, "faults.actuator.limp_joint");
  act.limp_start_s = c.getInRange("faults.actuator.limp_start_s", kTime);

  f.kicks = parseKicks(c);
  const double mu = c.getInRange("faults.world.floor_friction", Range::closed(0, 2));
  if (mu != 0 && mu < 0.1) {
    throw InputError(c.origin("faults.world.floor_friction") + ": key 'faults.world.floor_friction': expected 0 " +
                     "(the scene's) or a number in [0.1, 2], got " + numberText(mu));
  }
  f.floor_friction = mu;

  sim::CameraSensorParams& cam = sim.camera_sensor;
  cam.fault_drop_probability = c.getInRange("faults.camera.drop_probability", Range::closed(0, 0.5));
  cam.fault_latency_s = c.getInRange("faults.camera.latency_s", Range::closed(0, 0.15));
  cam.hole_fraction = c.getInRange("faults.camera.depth_hole_fraction", Range::closed(0, 0.5));
  cam.hole_radius_px = c.getIntInRange("faults.camera.depth_hole_radius_px", 0, 50);
}

nlohmann::json faultsSummary(const SimSetup& sim) {
  const FaultSetup& f = sim.faults;
  nlohmann::json j = nlohmann::json::object();
  const sim::StateFaultParams& st = f.state;
  if (st.active()) {
    nlohmann::json s = nlohmann::json::object();
    if (st.noise) {
      s["noise"] = {{"orientation_sigma_rad", st.orientation_sigma_rad}, {"angvel_sigma_radps", st.angvel_sigma_radps},
                    {"linvel_sigma_mps", st.linvel_sigma_mps}, {"q_sigma_rad", st.q_sigma_rad},
                    {"qd_sigma_radps", st.qd_sigma_radps}};
    }
    if (!st.orientation_bias_rad.isZero(0)) s["orientation_bias_rad"] = vecJson(st.orientation_bias_rad);
    if (!st.angvel_bias_radps.isZero(0)) s["angvel_bias_radps"] = vecJson(st.angvel_bias_radps);
    if (!st.linvel_bias_mps.isZero(0)) s["linvel_bias_mps"] = vecJson(st.linvel_bias_mps);
    if (st.q_bias_rad != 0) s["q_bias_rad"] = st.q_bias_rad;
    if (st.qd_bias_radps != 0) s["qd_bias_radps"] = st.qd_bias_radps;
    if (st.stuck.kind != sim::StateChannel::Kind::None && st.stuck_ticks > 0) {
      s["stuck"] = {{"channel", channelName(st.stuck)}, {"start_s", st.stuck_start_s}, {"ticks", st.stuck_ticks}};
    }
    if (st.dropout.kind != sim::StateChannel::Kind::None && st.dropout_ticks > 0) {
      s["dropout"] = {{"channel", channelName(st.dropout)}, {"start_s", st.dropout_start_s}, {"ticks", st.dropout_ticks}};
    }
    j["state"] = s;
  }
  const sim::ModelMismatch& mm = f.model;
  if (mm.active()) {
    nlohmann::json m = nlohmann::json::object();
    if (mm.trunk_mass_scale != 1) m["trunk_mass_scale"] = mm.trunk_mass_scale;
    if (mm.trunk_inertia_scale != 1) m["trunk_inertia_scale"] = mm.trunk_inertia_scale;
    if (!mm.com_offset_m.isZero(0)) m["com_offset_m"] = vecJson(mm.com_offset_m);
    if (mm.arm_payload_kg != 0) m["arm_payload_kg"] = mm.arm_payload_kg;
    if (mm.leg_mass_scale != 1) m["leg_mass_scale"] = mm.leg_mass_scale;
    j["model"] = m;
  }
  const sim::ActuatorFaultParams& a = f.actuator;
  if (a.active()) {
    nlohmann::json m = nlohmann::json::object();
    if (a.delay_ticks > 0) m["delay_ticks"] = a.delay_ticks;
    if (a.weak_actuator >= 0 && a.weak_scale != 1) {
      m["scale_joint"] = std::string(kActuatorNames[a.weak_actuator]);
      m["scale"] = a.weak_scale;
    }
    if (a.limp_actuator >= 0) {
      m["limp_joint"] = std::string(kActuatorNames[a.limp_actuator]);
      m["limp_start_s"] = a.limp_start_s;
    }
    j["actuator"] = m;
  }
  if (!f.kicks.empty() || f.floor_friction > 0) {
    nlohmann::json w = nlohmann::json::object();
    if (!f.kicks.empty()) {
      nlohmann::json ks = nlohmann::json::array();
      for (const auto& k : f.kicks) {
        ks.push_back({{"start_s", k.start_s}, {"delta_v_mps", vecJson(k.delta_v_mps)}, {"window_s", k.window_s}});
      }
      w["kicks"] = ks;
    }
    if (f.floor_friction > 0) w["floor_friction"] = f.floor_friction;
    j["world"] = w;
  }
  const sim::CameraSensorParams& cam = sim.camera_sensor;
  if (cam.fault_drop_probability > 0 || cam.fault_latency_s > 0 || cam.hole_fraction > 0) {
    nlohmann::json m = nlohmann::json::object();
    if (cam.fault_drop_probability > 0) m["drop_probability"] = cam.fault_drop_probability;
    if (cam.fault_latency_s > 0) m["latency_s"] = cam.fault_latency_s;
    if (cam.hole_fraction > 0) {
      m["depth_hole_fraction"] = cam.hole_fraction;
      m["depth_hole_radius_px"] = cam.hole_radius_px;
    }
    j["camera"] = m;
  }
  return j;
}

}  // namespace sag::app
