// McapChannels: what run.mcap holds, channel by channel (docs/foxglove.md): the schemas and channels of a run and
// its messages, JSON-encoded with JSON schemas (Foxglove's own for /tf, /camera/*, /scene and /events; sag's for
// the rest, config/foxglove/schemas/). It turns one sampled tick, one camera frame or one event into messages;
// app/run_mcap.h calls it on the recording thread. Times are the simulated time in ns.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "app/scenario.h"
#include "app/tick_record.h"
#include "mcap/mcap_writer.h"
#include "robot/vision/camera_model.h"
#include "sim/renderer.h"

namespace sag::app {

// One sampled tick, copied on the physics thread: the record and the world's body poses.
struct McapTick {
  TickRecord rec;
  std::vector<double> xpos, xquat;  // every body, world (sized at set-up: 3 and 4 per body)
  bool state = false, tf = false, scene = false;  // which channels take this sample
  bool detection = false;  // a frame was processed at this tick (/camera/detection)
};

// One frame the robot received: its capture time, the tick it arrived at, and the images.
struct McapFrame {
  double t_s = 0, stamp_s = 0;  // arrival, capture [s]
  sim::RgbdFrame image;  // rgb and depth_m (0: invalid)
  bool with_depth = false;
};

class McapChannels {
 public:
  // Writes the schemas and channels. Throws std::runtime_error (the path) when the file cannot be written,
  // InputError when a schema file is missing.
  McapChannels(const Scenario& s, const mjModel* m, const std::string& path);
  void tick(const McapTick& k);
  void frame(const McapFrame& f);
  void event(double t_s, const std::string& json_line);  // one line of events.jsonl
  void close();
  // Messages written per topic, so far.
  const std::map<std::string, long>& counts() const { return counts_; }
  long messages() const;

 private:
  struct Channel {
    std::uint16_t id = 0;
    std::uint32_t seq = 0;
    std::string topic;
  };
  std::uint16_t add(const std::string& topic, const std::string& schema);
  void put(std::uint16_t c, double t_s, const std::string& json);
  void tf(const McapTick& k);
  void scene(const McapTick& k);
  void state(const McapTick& k);
  void detection(const TickRecord& r);
  void staticScene(const McapTick& k);

  const Scenario& s_;
  const mjModel* m_;
  mcap::Writer w_;
  std::map<std::string, std::uint16_t> schemas_;
  std::vector<Channel> channels_;  // by channel id - 1
  std::map<std::string, long> counts_;
  std::uint16_t tf_ = 0, color_ = 0, depth_ = 0, calib_ = 0, detection_ = 0, scene_ = 0, joints_ = 0, grf_ = 0,
                features_ = 0, base_cmd_ = 0, phase_ = 0, supervisor_ = 0, events_ = 0;
  vision::CameraIntrinsics K_;
  std::vector<int> robot_bodies_;  // bodies of the robot's tree (the trunk first)
  std::vector<int> moving_;        // bodies outside the robot that move (free joints, mocap), with geoms
  int cam_ = -1;                   // the robot's camera in the model
  std::string base_frame_, optical_frame_;
  bool static_sent_ = false;
  std::vector<std::uint8_t> png_;  // encoded image buffers, reused
  std::string b64_, text_;
};

}  // namespace sag::app
