// A scenario: the typed, validated form of a scenario YAML (config/defaults.yaml lists every key), split by
// what each part is for: the simulation set-up, the controller parameters, the behaviour, the outputs and
// the success criteria.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "common/config.h"
#include "common/config_table.h"
#include "robot/robot_params.h"
#include "mcap/mcap_writer.h"
#include "sim/camera_sensor.h"
#include "sim/faults.h"
#include "sim/sensor_faults.h"
#include "sim/imu_model.h"
#include "sim/joint_sensors.h"
#include "sim/object_mover.h"
#include "sim/people.h"
#include "sim/room/room_scene.h"
#include "sim/video_writer.h"
#include "sim/world.h"

namespace sag::app {

// Injected faults (keys faults.*, sim/faults.h): all off by default.
struct FaultSetup {
  sim::SensorFaultParams state;       // faults on the sensors' readings (faults.state.*)
  sim::ActuatorFaultParams actuator;  // between the command and the motors
  sim::ModelMismatch model;           // the world's robot against the controller's model
  std::vector<sim::Kick> kicks;       // velocity kicks of the trunk
  double floor_friction = 0;          // the floor's sliding friction, 0: the scene's
  // One foot on a slippery patch: its sliding friction from slip_start_s on (slip_leg -1: none).
  int slip_leg = -1;
  double slip_friction = 0.1, slip_start_s = 0;
  // A step of the IMU's biases at imu_step_s (a shock, a temperature jump; imu_step_s < 0: none).
  double imu_step_s = -1;
  Eigen::Vector3d imu_step_gyro_radps = Eigen::Vector3d::Zero(), imu_step_accel_mps2 = Eigen::Vector3d::Zero();
  // The camera's faults are in SimSetup::camera_sensor (fault_drop_probability, fault_latency_s, hole_*).
};

// The simulated world at t = 0 and what the simulator does during the run.
struct SimSetup {
  std::string scene_path;
  double duration_s = 5;
  unsigned seed = 0;
  Eigen::Vector3d base_position = Eigen::Vector3d(0, 0, 0.5);
  double base_yaw_rad = 0;
  JointVector q_init = JointVector::Zero();
  Eigen::Vector2d stool_xy = Eigen::Vector2d::Zero();
  Eigen::Vector3d bottle_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond bottle_rot = Eigen::Quaterniond::Identity();  // world <- the bottle (a room's lying target)
  // A generated room (keys scene.*, objects.target*; sim/room/): drawn from the seed at load; scene_path is then
  // the room's MJCF, stool_xy, bottle_position and bottle_rot its support and target.
  sim::RoomParams room;
  std::string room_category = "any";  // scene.category
  sim::RoomScene room_scene;          // the room drawn (room.enabled)
  std::string target_kind = "bottle";
  // A second blue object (models/scene_arena.xml body "distractor", a blue crate): off, it waits outside the
  // room behind the back wall, where the camera can never see it (kDistractorParked).
  static inline const Eigen::Vector3d kDistractorParked{-6.6, 0.0, 0.125};
  bool distractor_enabled = false;
  Eigen::Vector3d distractor_position = kDistractorParked;  // its centre, world [m]
  std::vector<sim::Push> pushes;
  Eigen::Vector2d stool2_xy = Eigen::Vector2d(5.0, -5.0);  // a second stool (parked in a corner by default)
  std::vector<sim::ObjectMove> object_moves;  // the bottle carried elsewhere by a mocap hand during the run
  std::vector<sim::PersonScript> people;      // scripted people (keys people, person_push.*)
  std::vector<sim::Throw> throws;             // the bottle thrown between them (keys throws.*)
  bool camera_enabled = true;
  int camera_width = 640, camera_height = 480;
  int camera_render_threads = 1;  // camera.render_threads: frames rendered off the physics thread (0: on it)
  bool camera_textures = false;   // camera.textures: the camera sees the floor's checker (sim::CameraScene)
  sim::CameraSensorParams camera_sensor;
  // What the robot's sensors read of the truth (keys sensors.*): the trunk IMU, the joint encoders and torques.
  sim::ImuModelParams imu;
  sim::JointSensorParams joint_sensors;
  double fall_min_height_m = 0.25, fall_max_tilt_deg = 60;  // a fall ends the run
  FaultSetup faults;
  // Why the trunk counts as fallen (fall.*: too low, tilted too far, or not finite), or nullptr. One rule for
  // `sag run` and `sag view`.
  const char* fallReason(const Eigen::Vector3d& base_pos, double tilt_deg) const {
    if (!base_pos.allFinite() || !std::isfinite(tilt_deg)) return "trunk state not finite";
    if (base_pos.z() < fall_min_height_m) return "trunk below fall.min_base_height_m";
    if (tilt_deg > fall_max_tilt_deg) return "trunk tilt beyond fall.max_tilt_deg";
    return nullptr;
  }
};

struct OutputSetup {
  bool video_enabled = true;
  double video_fps = 30;
  bool video_thread = true;  // video.render_thread: drawn and encoded off the physics thread (app/video_recorder.h)
  int video_width = 960, video_height = 540;
  std::string video_preset = sim::VideoWriter::kDefaultPreset;  // video.preset: x264's
  double view_distance_m = 3.2, view_azimuth_deg = 135, view_elevation_deg = -20;
  double log_rate_hz = 100;
  // run.mcap (record.mcap.*, app/run_mcap.h): on by default, sampled from the 1 kHz ticks at these rates.
  bool mcap_enabled = true;
  double mcap_state_rate_hz = 100, mcap_tf_rate_hz = 50, mcap_scene_rate_hz = 10;
  int mcap_camera_every = 1;  // every n-th frame the robot received (0: no images)
  bool mcap_depth = true;
  int mcap_depth_every = 6;   // of those, every n-th with its depth
  std::string mcap_color_format = "jpeg";
  int mcap_jpeg_quality = 90, mcap_png_level = 1;
  mcap::Compression mcap_compression = mcap::Compression::Zstd;
  int mcap_chunk_kb = 1024;
};

// The success checks a scenario may ask for (success.checks), parsed once.
enum class Check { Height, Tilt, Drift, Speed, Heading, Recovered, Stiffness, Wrist, Centred, InView, Grasped,
                   Behaviour, Recentred, NoCollision };
inline constexpr const char* kCheckNames[] = {"height",    "tilt",  "drift",   "speed",   "heading",
                                              "recovered", "stiffness", "wrist", "centred", "in_view",
                                              "grasped",   "behaviour", "recentred", "no_collision"};
inline const char* toString(Check c) { return kCheckNames[static_cast<int>(c)]; }

struct Criteria {
  std::vector<Check> checks;
  double max_base_height_error_m = 0.02, max_tilt_deg = 5, settle_s = 0.5;
  double max_drift_m = 0.3, speed_tolerance_rel = 0.15, heading_tolerance_deg = 15;
  double stiffness_tolerance_rel = 0.15, max_wrist_error_mm = 20;
  double max_time_to_center_s = 1.5, max_feature_err = 0.15;
  double max_recenter_time_s = 1.5;  // recentred: after each person's push
  double vision_metrics_start_s = 0.5;  // feature statistics from here [s]
  double min_lift_m = 0.10, hold_s = 2.0;  // grasped
  double pad_contact_n = 1.0;  // grasped: a pad touches above this normal force (the simulator's contact) [N]
};

struct Scenario {
  std::string name;
  std::string file;  // the YAML it came from
  Config config;     // the exact configuration (with --set overrides)
  std::string description;

  SimSetup sim;
  RobotParams robot;  // the robot's computer (robot/robot_params.h)
  OutputSetup outputs;
  Criteria success;
};

// The stated ranges of the numeric keys, shared by the loaders (scenario.cpp, scenario_people.cpp; the keys' own
// ranges are next to their getters). config/defaults.yaml's header and comments write them; a value outside is an
// error naming the key, its file and line (or the --set argument) and the range.
namespace ranges {
constexpr double kDay = 86400;      // durations and times: at most a day [s]
constexpr double kFar = 100;        // positions and lengths: the arena, at most 100 m [m]
constexpr double kMaxForce = 1e5;   // forces [N] (the robot weighs 1.4 kN)
constexpr Range kTime = Range::closed(0, kDay);             // a time in the run [s]
constexpr Range kTimeOrNever = Range::closed(-1, kDay);     // the same, -1: never
constexpr Range kDuration = Range::leftOpen(0, kDay);       // [s]
constexpr Range kPosition = Range::closed(-kFar, kFar);     // world [m]
constexpr Range kGain = Range::closed(0, 1e6);              // PD gains [N/m, N s/m, N m/rad, N m s/rad]
constexpr Range kForce = Range::closed(0, kMaxForce);       // [N]
constexpr Range kSpeed = Range::closed(-5, 5);              // base velocity commands [m/s]
constexpr Range kYawRate = Range::closed(-10, 10);          // [rad/s]
constexpr Range kAngleDeg = Range::closed(-360, 360);       // headings, azimuths [deg]
constexpr Range kJointRad = Range::closed(-6.3, 6.3);       // joint positions, |q| <= 2 pi [rad]
}  // namespace ranges

// Names of the scenarios shipped in config/scenarios/.
std::vector<std::string> scenarioNames();
// SCENARIO is a name from config/scenarios/ or a path to a YAML file. Throws InputError.
std::string resolveScenario(const std::string& name_or_path);
// Every key a scenario may set, with its unit and range, from the configuration tables (scenario_tables.h).
std::vector<KeyInfo> scenarioKeys();
// The summary's "faults" block: each active fault with its level ({} when none is on).
nlohmann::json faultsSummary(const Scenario& s);

// Loads, applies the --set overrides, validates. Throws InputError naming file, key and expectation.
// = loadScenarioFromText(the file's text, its path, sets, Config::loadDefaults(config/defaults.yaml)).
Scenario loadScenario(const std::string& name_or_path, const std::vector<std::string>& sets);
// The same from the scenario YAML `text`; `source` is its path (named in the errors; its stem is the name).
Scenario loadScenarioFromText(const std::string& text, const std::string& source, const std::vector<std::string>& sets,
                              const Config& defaults);

// A generated room for summary.json's "scene" block: its name, category, variant, target, support, obstacles and
// other objects by kind, person, light (scenario_room.cpp).
nlohmann::json roomSummary(const sim::RoomScene& room);

}  // namespace sag::app
