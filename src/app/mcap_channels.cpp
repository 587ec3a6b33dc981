#include "app/mcap_channels.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/config.h"
#include "robot/model/robot_description.h"

namespace sag::app {

namespace {

using nlohmann::json;

json stamp(double t_s) {
  const double ns = std::max(0.0, std::round(t_s * 1e9));
  const auto n = static_cast<std::uint64_t>(ns);
  return {{"sec", n / 1000000000ull}, {"nsec", n % 1000000000ull}};
}
json vec(const double* p) { return {{"x", p[0]}, {"y", p[1]}, {"z", p[2]}}; }
json vec(const Eigen::Vector3d& p) { return vec(p.data()); }
json quat(const Eigen::Quaterniond& q) { return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}; }
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }  // JSON has no NaN

struct Pose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Pose operator*(const Pose& b) const { return {p + q * b.p, q * b.q}; }
  Pose inverse() const { return {-(q.conjugate() * p), q.conjugate()}; }
};
Pose mjPose(const double* pos, const double* wxyz) { return {Eigen::Vector3d(pos), {wxyz[0], wxyz[1], wxyz[2], wxyz[3]}}; }
Pose bodyPose(const McapTick& k, int b) { return mjPose(&k.xpos[3 * b], &k.xquat[4 * b]); }
json pose(const Pose& x) { return {{"position", vec(x.p)}, {"orientation", quat(x.q)}}; }

json transform(double t, const std::string& parent, const std::string& child, const Pose& x) {
  return {{"timestamp", stamp(t)}, {"parent_frame_id", parent}, {"child_frame_id", child},
          {"translation", vec(x.p)}, {"rotation", quat(x.q)}};
}

std::string bodyName(const mjModel* m, int b) {
  const char* n = mj_id2name(m, mjOBJ_BODY, b);
  return n && n[0] ? n : "body" + std::to_string(b);
}

bool moves(const mjModel* m, int b) {  // a free joint, a hinge or a mocap somewhere up the tree
  for (; b > 0; b = m->body_parentid[b]) {
    if (m->body_jntnum[b] > 0 || m->body_mocapid[b] >= 0) return true;
  }
  return false;
}

// A geom as a Foxglove primitive (cube, sphere or cylinder; a mesh as its box); appended to entity e.
void addPrimitive(const mjModel* m, int g, const Pose& body, json& e) {
  Pose local = mjPose(m->geom_pos + 3 * g, m->geom_quat + 4 * g);
  const double* sz = m->geom_size + 3 * g;
  const float* c = m->geom_matid[g] >= 0 ? m->mat_rgba + 4 * m->geom_matid[g] : m->geom_rgba + 4 * g;
  const json color = {{"r", c[0]}, {"g", c[1]}, {"b", c[2]}, {"a", c[3]}};
  if (c[3] <= 0) return;  // invisible (sites, collision-only geoms drawn as nothing in the scene)
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
      e["cubes"].push_back({{"pose", pose(body * local)}, {"size", vec(Eigen::Vector3d(2 * Eigen::Vector3d(sz)))},
                            {"color", color}});
      break;
    case mjGEOM_SPHERE:
    case mjGEOM_ELLIPSOID: {
      const Eigen::Vector3d d = m->geom_type[g] == mjGEOM_SPHERE ? Eigen::Vector3d::Constant(2 * sz[0])
                                                                 : Eigen::Vector3d(2 * Eigen::Vector3d(sz));
      e["spheres"].push_back({{"pose", pose(body * local)}, {"size", vec(d)}, {"color", color}});
      break;
    }
    case mjGEOM_CYLINDER:
    case mjGEOM_CAPSULE: {  // a capsule as the cylinder of its full length
      const double len = 2 * sz[1] + (m->geom_type[g] == mjGEOM_CAPSULE ? 2 * sz[0] : 0.0);
      e["cylinders"].push_back({{"pose", pose(body * local)}, {"size", vec(Eigen::Vector3d(2 * sz[0], 2 * sz[0], len))},
                                {"bottom_scale", 1}, {"top_scale", 1}, {"color", color}});
      break;
    }
    case mjGEOM_MESH: {  // MuJoCo stores a mesh's vertices in its geom's frame
      const int id = m->geom_dataid[g];
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
      for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
        const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
        const Eigen::Vector3d x(p[0], p[1], p[2]);
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      if (m->mesh_vertnum[id] == 0) return;
      local.p += local.q * (0.5 * (lo + hi));
      e["cubes"].push_back({{"pose", pose(body * local)}, {"size", vec(Eigen::Vector3d(hi - lo))}, {"color", color}});
      break;
    }
    default:  // planes (the floor: Foxglove draws its grid) and height fields
      break;
  }
}

json entity(double t, const std::string& frame, const std::string& id) {
  return {{"timestamp", stamp(t)}, {"frame_id", frame}, {"id", id}, {"lifetime", stamp(0)},
          {"frame_locked", false}, {"metadata", json::array()}, {"arrows", json::array()},
          {"cubes", json::array()}, {"spheres", json::array()}, {"cylinders", json::array()},
          {"lines", json::array()}, {"triangles", json::array()}, {"texts", json::array()},
          {"models", json::array()}};
}

// config/foxglove/schemas/: Foxglove's as <Type>.json (from @foxglove/schemas), sag's as sag.<Type>.json.
std::string readSchema(const std::string& name) {
  const std::string file = name.rfind("foxglove.", 0) == 0 ? name.substr(9) : name;
  const std::string path = sagRoot() + "/config/foxglove/schemas/" + file + ".json";
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read the JSON schema of " + name + " (run.mcap)");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void base64(const std::vector<std::uint8_t>& in, std::string& out) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out.clear();
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = in[i] << 16 | in[i + 1] << 8 | in[i + 2];
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], k[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = in[i] << 16;
    out += {k[v >> 18], k[v >> 12 & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = in[i] << 16 | in[i + 1] << 8;
    out += {k[v >> 18], k[v >> 12 & 63], k[v >> 6 & 63], '='};
  }
}

}  // namespace

McapChannels::McapChannels(const Scenario& s, const mjModel* m, const std::string& path)
    : s_(s), m_(m), w_(path, [&] {
        mcap::WriterOptions o;
        o.compression = s.outputs.mcap_compression;
        o.chunk_size = static_cast<std::size_t>(s.outputs.mcap_chunk_kb) * 1024;
        o.profile = "";  // JSON-encoded channels with JSON schemas: no ROS profile
        return o;
      }()) {
  const RobotDescription& r = s.robot.robot;
  const int base = mj_name2id(m, mjOBJ_BODY, r.base_body.c_str());
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_rootid[b] == m->body_rootid[base]) robot_bodies_.push_back(b);
    else if (moves(m, b) && m->body_geomnum[b] > 0) moving_.push_back(b);
  }
  base_frame_ = bodyName(m, base);
  cam_ = mj_name2id(m, mjOBJ_CAMERA, r.camera.c_str());
  optical_frame_ = r.camera + "_optical";
  K_ = vision::cameraIntrinsics(m, cam_, s.sim.camera_width, s.sim.camera_height);
  tf_ = add("/tf", "foxglove.FrameTransforms");
  if (s.sim.camera_enabled && s.outputs.mcap_camera_every > 0) {
    color_ = add("/camera/color", "foxglove.CompressedImage");
    if (s.outputs.mcap_depth) depth_ = add("/camera/depth", "foxglove.CompressedImage");
    calib_ = add("/camera/calibration", "foxglove.CameraCalibration");
  }
  detection_ = add("/camera/detection", "foxglove.ImageAnnotations");
  scene_ = add("/scene", "foxglove.SceneUpdate");
  joints_ = add("/joint_states", "sag.JointStates");
  grf_ = add("/grf", "sag.GroundReactionForces");
  features_ = add("/features", "sag.Features");
  base_cmd_ = add("/base_command", "sag.BaseCommand");
  phase_ = add("/phase", "sag.Phase");
  supervisor_ = add("/supervisor", "sag.Supervisor");
  events_ = add("/events", "foxglove.Log");
  w_.addMetadata("sag", {{"scenario", s.name}, {"robot", r.name}, {"seed", std::to_string(s.sim.seed)},
                         {"base_frame", base_frame_}, {"camera_frame", optical_frame_}});
}

std::uint16_t McapChannels::add(const std::string& topic, const std::string& schema) {
  auto it = schemas_.find(schema);
  if (it == schemas_.end()) it = schemas_.emplace(schema, w_.addSchema(schema, "jsonschema", readSchema(schema))).first;
  const std::uint16_t id = w_.addChannel(it->second, topic, "json");
  channels_.push_back({id, 0, topic});
  counts_[topic] = 0;
  return id;
}

void McapChannels::put(std::uint16_t c, double t_s, const std::string& json) {
  Channel& ch = channels_[c - 1];
  const auto ns = static_cast<std::uint64_t>(std::max(0.0, std::round(t_s * 1e9)));
  w_.write(c, ch.seq++, ns, ns, json.data(), json.size());
  ++counts_[ch.topic];
}

long McapChannels::messages() const {
  long n = 0;
  for (const auto& [topic, c] : counts_) n += c;
  return n;
}

void McapChannels::tick(const McapTick& k) {
  if (k.tf) tf(k);
  if (k.scene) scene(k);
  if (k.state) state(k);
  if (k.detection) detection(k.rec);
}

// /tf: world -> trunk (the truth) -> every link of the legs and the arm -> the camera's optical frame; world ->
// odom (the estimator's odometry frame, registered at the start: the identity) -> trunk's estimate and the
// horizontal frame (its origin and yaw, as the robot's computer has them).
void McapChannels::tf(const McapTick& k) {
  const double t = k.rec.t_s;
  json tfs = json::array();
  for (const int b : robot_bodies_) {
    const int parent = m_->body_parentid[b];
    const Pose x = parent == 0 ? bodyPose(k, b) : bodyPose(k, parent).inverse() * bodyPose(k, b);
    tfs.push_back(transform(t, parent == 0 ? "world" : bodyName(m_, parent), bodyName(m_, b), x));
  }
  const int cam = cam_;
  // MuJoCo's camera looks along its -z with y up; the optical frame (REP-103) looks along z with y down.
  const Pose optical = mjPose(m_->cam_pos + 3 * cam, m_->cam_quat + 4 * cam) *
                       Pose{Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 1, 0, 0)};
  tfs.push_back(transform(t, bodyName(m_, m_->cam_bodyid[cam]), optical_frame_, optical));
  tfs.push_back(transform(t, "world", "odom", Pose{}));
  const estimation::BaseEstimate& est = k.rec.robot.base;
  tfs.push_back(transform(t, "odom", base_frame_ + "_estimate", Pose{est.pos, est.quat}));
  const Eigen::Vector3d fwd = est.quat * Eigen::Vector3d::UnitX();
  const double yaw = std::atan2(fwd.y(), fwd.x());
  tfs.push_back(transform(t, "odom", "horizontal_frame",
                          Pose{est.pos, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))}));
  put(tf_, t, json{{"transforms", tfs}}.dump());
}

// The static world once (lifetime 0: for ever), then what moves (the bottle, people, clutter) and the robot's
// detected object (its last sighting, odometry frame, the target's size).
void McapChannels::staticScene(const McapTick& k) {
  const double t = k.rec.t_s;
  json e = entity(t, "world", "static");
  for (int g = 0; g < m_->ngeom; ++g) {
    const int b = m_->geom_bodyid[g];
    if (!moves(m_, b) && m_->body_rootid[b] != m_->body_rootid[robot_bodies_[0]]) {
      addPrimitive(m_, g, bodyPose(k, b), e);
    }
  }
  put(scene_, t, json{{"deletions", json::array()}, {"entities", {e}}}.dump());
  static_sent_ = true;
}

void McapChannels::scene(const McapTick& k) {
  const double t = k.rec.t_s;
  if (!static_sent_) staticScene(k);
  json ents = json::array();
  for (const int b : moving_) {
    json e = entity(t, "world", bodyName(m_, b));
    const Pose body = bodyPose(k, b);
    for (int g = m_->body_geomadr[b]; g < m_->body_geomadr[b] + m_->body_geomnum[b]; ++g) addPrimitive(m_, g, body, e);
    ents.push_back(e);
  }
  const vision::PerceptionOut& p = k.rec.robot.perception;
  if (p.everSeen() && p.object_world.allFinite()) {
    json e = entity(t, "odom", "detected_object");
    e["cubes"].push_back({{"pose", pose(Pose{p.object_world, Eigen::Quaterniond::Identity()})},
                          {"size", vec(s_.sim.room.target.size_m)},
                          {"color", {{"r", 0.1}, {"g", 1.0}, {"b", 0.2}, {"a", 0.5}}}});
    ents.push_back(e);
  }
  put(scene_, t, json{{"deletions", json::array()}, {"entities", ents}}.dump());
}

// The JSON channels of sag's own schemas (config/foxglove/schemas/sag.*.json).
void McapChannels::state(const McapTick& k) {
  const TickRecord& r = k.rec;
  const RobotReport& rep = r.robot;
  const RobotDescription& robot = s_.robot.robot;
  const double t = r.t_s;
  json names = json::array(), q = json::array(), qd = json::array(), tau = json::array();
  for (int j = 0; j < kNumJoints; ++j) {
    if (!robot.hasJoint(j)) continue;  // an empty arm slot
    names.push_back(robot.jointName(j));
    q.push_back(r.state.q[j]);
    qd.push_back(r.state.qd[j]);
    tau.push_back(j < kGripperJoint ? json(r.applied[j]) : json(nullptr));  // the gripper: one tendon motor
  }
  put(joints_, t, json{{"timestamp", stamp(t)}, {"name", names}, {"position", q}, {"velocity", qd}, {"effort", tau},
                       {"gripper_force_n", r.applied[kGripperActuator]}}.dump());
  json legs = json::array();
  for (int l = 0; l < kNumLegs; ++l) {
    legs.push_back({{"name", robot.legName(l)}, {"qp", vec(rep.grf[l])}, {"truth", vec(r.foot_force[l])},
                    {"estimate", vec(rep.foot_force_est[l])}, {"stance", rep.wbc.stance[l]},
                    {"contact_estimate", rep.foot_contact[l]}, {"contact_truth", r.state.foot_contact[l]}});
  }
  auto wrench = [](const Eigen::Matrix<double, 6, 1>& w) {
    return json{{"force", vec(w.data())}, {"torque", vec(w.data() + 3)}};
  };
  const json trunk{{"desired", wrench(rep.wrench_des)}, {"qp", wrench(rep.wrench_qp)}};
  put(grf_, t, json{{"timestamp", stamp(t)}, {"legs", legs}, {"trunk_wrench", trunk}}.dump());
  const vision::Detection& d = rep.perception.det;
  static const char* kIbvs[] = {"idle", "tracking", "no_target", "too_close"};
  put(features_, t,
      json{{"timestamp", stamp(t)}, {"error", {rep.wbc.feature_error.x(), rep.wbc.feature_error.y(),
                                               rep.wbc.feature_error.z()}},
           {"servoing", rep.wbc.servoing}, {"ibvs", kIbvs[static_cast<int>(rep.wbc.ibvs_status)]},
           {"detected", d.valid}, {"center_px", {num(d.center_px.x()), num(d.center_px.y())}},
           {"depth_m", num(d.depth_m)}, {"frame_age_s", num(rep.perception.frame_age_s)}}.dump());
  const locomotion::BaseCommand& c = rep.wbc.base_cmd;
  put(base_cmd_, t, json{{"timestamp", stamp(t)}, {"vx", c.vx}, {"vy", c.vy}, {"yaw_rate", c.yaw_rate},
                         {"height", c.height}, {"pitch", c.pitch}, {"trot", rep.wbc.trotting}}.dump());
  put(phase_, t, json{{"timestamp", stamp(t)}, {"phase", rep.phase}, {"estimation_source", rep.estimation_source},
                      {"finished", rep.finished}, {"succeeded", rep.succeeded}}.dump());
  json mons = json::array();
  for (int i = 0; i < control::kNumMonitors; ++i) {
    const control::MonitorStats& ms = rep.monitors[i];
    mons.push_back({{"name", std::string(control::toString(static_cast<control::Monitor>(i)))},
                    {"active", ms.active}, {"ticks", ms.ticks}, {"episodes", ms.episodes}});
  }
  put(supervisor_, t, json{{"timestamp", stamp(t)}, {"damping", rep.damping},
                           {"reason", std::string(control::toString(rep.trip_reason))}, {"monitors", mons}}.dump());
}

namespace {

// A compressed image's JSON, written by hand: the base64 text needs no escaping, and a JSON library would scan
// its few hundred kilobytes character by character.
void imageJson(double stamp_s, const std::string& frame_id, const char* format, const std::string& b64,
               std::string& out) {
  const json head = {{"timestamp", stamp(stamp_s)}, {"frame_id", frame_id}, {"format", format}};
  out = head.dump();
  out.pop_back();  // the closing brace
  out += ",\"data\":\"";
  out += b64;
  out += "\"}";
}

}  // namespace

// A frame the robot received: colour (JPEG or PNG) and depth (16-bit PNG, mm) stamped at its capture, logged at
// its arrival; the calibration with each.
void McapChannels::frame(const McapFrame& f) {
  const sim::RgbdFrame& im = f.image;
  const bool jpeg = s_.outputs.mcap_color_format == "jpeg";
  const OutputSetup& o = s_.outputs;
  sim::encodeRgb(im.rgb.data(), im.width, im.height, jpeg ? "jpeg" : "png", o.mcap_jpeg_quality, o.mcap_png_level,
                 png_);
  base64(png_, b64_);
  imageJson(f.stamp_s, optical_frame_, jpeg ? "jpeg" : "png", b64_, text_);
  put(color_, f.t_s, text_);
  if (depth_ && f.with_depth) {
    sim::encodeDepthPng16(im.depth_m.data(), im.width, im.height, o.mcap_png_level, png_);
    base64(png_, b64_);
    imageJson(f.stamp_s, optical_frame_, "png", b64_, text_);
    put(depth_, f.t_s, text_);
  }
  const vision::CameraIntrinsics& K = K_;
  put(calib_, f.t_s,
      json{{"timestamp", stamp(f.stamp_s)}, {"frame_id", optical_frame_}, {"width", K.width}, {"height", K.height},
           {"distortion_model", "plumb_bob"}, {"D", {0, 0, 0, 0, 0}},
           {"K", {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1}}, {"R", {1, 0, 0, 0, 1, 0, 0, 0, 1}},
           {"P", {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0}}}.dump());
}

// The detection of the frame processed at this tick, drawn on the image: its box, and the servo's point.
void McapChannels::detection(const TickRecord& r) {
  const vision::Detection& d = r.robot.perception.det;
  json points = json::array(), circles = json::array();
  const json green = {{"r", 0.1}, {"g", 1.0}, {"b", 0.2}, {"a", 1.0}};
  if (d.valid) {
    const double x0 = d.bbox_x, y0 = d.bbox_y, x1 = d.bbox_x + d.bbox_w, y1 = d.bbox_y + d.bbox_h;
    json box = json::array();
    for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) box.push_back({{"x", x}, {"y", y}});
    points.push_back({{"timestamp", stamp(d.stamp_s)}, {"type", 2 /* LINE_LOOP */}, {"points", box},
                      {"outline_color", green}, {"outline_colors", json::array()}, {"fill_color", green},
                      {"thickness", 2}});
    circles.push_back({{"timestamp", stamp(d.stamp_s)}, {"position", {{"x", d.center_px.x()}, {"y", d.center_px.y()}}},
                       {"diameter", 8}, {"thickness", 2}, {"fill_color", green}, {"outline_color", green}});
  }
  put(detection_, r.t_s, json{{"circles", circles}, {"points", points}, {"texts", json::array()}}.dump());
}

void McapChannels::event(double t_s, const std::string& json_line) {
  json e = json::parse(json_line);
  const std::string e0 = e.value("event", "");
  std::string what = e0;
  e.erase("t_s");
  e.erase("event");
  if (!e.empty()) what += " " + e.dump();
  // foxglove.Log's levels: 2 INFO, 3 WARNING, 4 ERROR.
  const int level = e0 == "fall" || e0 == "mujoco_reset" || e0 == "supervisor_damping" ? 4
                    : e0 == "monitor" || e0 == "interrupted"                          ? 3
                                                                                          : 2;
  put(events_, t_s, json{{"timestamp", stamp(t_s)}, {"level", level}, {"message", what},
                         {"name", "sag"}, {"file", "events.jsonl"}, {"line", 0}}.dump());
}

void McapChannels::close() { w_.close(); }

}  // namespace sag::app
