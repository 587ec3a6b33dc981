// The depth segmentation (vision/depth_segmentation.h) against the ground truth: MuJoCo's segmentation rendering of
// the benchmark's rooms (config/benchmarks/sag-rooms.yaml, the first scenes of each category), seen by the
// eye-in-hand camera from where the Approach sees them (the robot in its start posture, facing the target from 2.6,
// 1.9 and 1.3 m), the depth with the camera's noise. The target's segment must cover what the camera sees of it:
// intersection over union >= 0.8 in every frame where it is whole in view (not cut by the border, not hidden in
// part by a nearer surface); the same-colour box is never taken.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "robot/vision/depth_segmentation.h"
#include "sim/camera_sensor.h"
#include "sim/renderer.h"
#include "support/pipeline.h"

using namespace sag;

namespace {

struct Frame {
  sim::CameraFrame frame;
  std::vector<uint8_t> truth;  // 1: the target
  std::vector<int> geom;       // each pixel's model geom (-1: none)
  int truth_px = 0;
  bool truth_cut = false;     // the target touches the image border
  bool truth_hidden = false;  // a nearer surface hides part of it (the gripper, an obstacle)
  vision::CameraIntrinsics K;
  Eigen::Matrix3d cam_rot;
  Eigen::Vector3d cam_pos;
};

// The room of (category, seed) seen from `back_m` before the target, facing it.
Frame view(const app::Scenario& s, sim::World& world, double back_m) {
  const Eigen::Vector3d target = s.sim.bottle_position;
  const Eigen::Vector2d dir = target.head<2>().normalized();
  const Eigen::Vector2d xy = target.head<2>() - back_m * dir;
  world.setBasePose(Eigen::Vector3d(xy.x(), xy.y(), s.sim.base_position.z()), std::atan2(dir.y(), dir.x()));
  world.setJointPositions(s.sim.q_init);
  world.forward();
  const int cam = mj_name2id(world.model(), mjOBJ_CAMERA, "eye_in_hand");
  const int w = s.robot.perception.width, h = s.robot.perception.height;
  static sim::Renderer* renderer = nullptr;  // one GL context for the process; models differ per room
  static const mjModel* for_model = nullptr;
  if (for_model != world.model()) {
    delete renderer;
    renderer = new sim::Renderer(world.model(), w, h, 0);
    for_model = world.model();
  }
  Frame f;
  f.K = renderer->intrinsics(cam, w, h);
  sim::RgbdFrame rendered;
  renderer->renderCamera(world.data(), cam, w, h, rendered);
  sim::CameraSensorParams cp = s.sim.camera_sensor;
  cp.drop_probability = 0;
  sim::CameraSensor sensor(cp);
  EXPECT_TRUE(sensor.capture(rendered, 0.0));
  f.frame = *sensor.deliver(1.0);
  std::vector<int>& geom = f.geom;
  renderer->renderSegmentation(world.data(), cam, w, h, geom);
  const int bottle = mj_name2id(world.model(), mjOBJ_BODY, "bottle");
  f.truth.assign(geom.size(), 0);
  for (size_t i = 0; i < geom.size(); ++i) {
    if (geom[i] < 0 || world.model()->geom_bodyid[geom[i]] != bottle) continue;
    f.truth[i] = 1;
    ++f.truth_px;
    const int u = static_cast<int>(i) % w, v = static_cast<int>(i) / w;
    f.truth_cut = f.truth_cut || u == 0 || v == 0 || u == w - 1 || v == h - 1;
  }
  // Hidden in part: more than 5% of its outline borders a surface 5 cm nearer (the noiseless depth).
  int outline = 0, nearer = 0;
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const int i = v * w + u;
      if (!f.truth[i]) continue;
      bool edge = false, occluder = false;
      for (int j : {i - 1, i + 1, i - w, i + w}) {
        if (f.truth[j]) continue;
        edge = true;
        occluder = occluder || rendered.depth_m[j] < rendered.depth_m[i] - 0.05f;
      }
      outline += edge;
      nearer += occluder;
    }
  }
  f.truth_hidden = nearer > 0.05 * outline;
  const double* R = world.data()->cam_xmat + 9 * cam;
  Eigen::Matrix3d Rc;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Rc(i, j) = R[3 * i + j];
  f.cam_rot = Rc * Eigen::Vector3d(1, -1, -1).asDiagonal();
  f.cam_pos = Eigen::Vector3d(world.data()->cam_xpos[3 * cam], world.data()->cam_xpos[3 * cam + 1],
                              world.data()->cam_xpos[3 * cam + 2]);
  return f;
}

double iou(const std::vector<uint8_t>& a, const cv::Mat& labels, int label) {
  long inter = 0, uni = 0;
  const int* lab = labels.ptr<int>(0);
  for (size_t i = 0; i < a.size(); ++i) {
    const bool b = label > 0 && lab[i] == label;
    inter += a[i] && b;
    uni += a[i] || b;
  }
  return uni ? static_cast<double>(inter) / uni : 0.0;
}

}  // namespace

TEST(DepthSegmentation, TheTargetsSegmentMatchesTheRenderedMaskInTheBenchmarksRooms) {
  const std::pair<const char*, int> categories[] = {{"open", 1000},  {"obstacle", 2000},   {"clutter", 3000},
                                                    {"lying", 4000}, {"distractor", 5000}, {"light", 6000}};
  int evaluated = 0, below = 0, distractor_taken = 0, neighbours = 0, matched = 0;
  double sum = 0, worst = 1, sum_colour = 0;
  for (const auto& [category, first] : categories) {
    for (int seed = first; seed < first + 5; ++seed) {
      const app::Scenario s = app::loadScenario(
          "sag-room", {"scene.category=" + std::string(category), "scenario.seed=" + std::to_string(seed)});
      app::Simulation sim(s);
      const double length = s.sim.room.target.size_m.maxCoeff(), width = s.sim.room.target.size_m.minCoeff();
      const vision::PerceptionParams& pp = s.robot.perception;
      vision::DepthSegmenter seg({}, pp.segmentation, length, width, pp.width, pp.height);
      vision::ColorSegmenter colour(pp.segmentation, pp.width, pp.height);
      for (double back : {2.6, 1.9, 1.3}) {
        const Frame f = view(s, sim.world(), back);
        vision::Candidates c;
        seg.detectAll(f.frame.image.rgb.data(), f.frame.image.depth_m.data(), f.K, 0.0, f.cam_rot, c);
        int chosen = -1;
        for (int i = 0; i < c.count && chosen < 0; ++i) chosen = c.det[i].shape_ok ? i : -1;
        const double q = chosen >= 0 ? iou(f.truth, seg.labels(), seg.labelOf(chosen)) : 0.0;
        // The colour segmenter's mask, all its blobs (the paper's detector, for comparison).
        vision::Candidates cc;
        colour.detectAll(f.frame.image.rgb.data(), f.frame.image.depth_m.data(), f.K, 0.0, cc);
        cv::Mat colour_labels;
        colour.mask().convertTo(colour_labels, CV_32S, 1.0 / 255);
        const double q_colour = iou(f.truth, colour_labels, 1);
        // The distractor: a chosen segment that misses the target's pixels.
        if (chosen >= 0 && q < 0.05) ++distractor_taken;
        std::printf(
            "%-10s %d %.1f m: truth %6d px%s%s, %d planes, %d candidates, chosen %d (%.2f x %.2f m, colour "
            "%.2f) IoU %.3f (colour's %.3f)\n",
            category, seed, back, f.truth_px, f.truth_cut ? " (cut)" : "", f.truth_hidden ? " (hidden)" : "",
            seg.planesFound(), c.count, chosen, chosen >= 0 ? c.det[chosen].extent_major_m : 0.0,
            chosen >= 0 ? c.det[chosen].extent_minor_m : 0.0, chosen >= 0 ? c.det[chosen].colour_fraction : 0.0, q,
            q_colour);
        for (int i = 0; i < c.count && std::getenv("SAG_DEBUG_SEGMENTATION"); ++i) {
          const vision::Detection& d = c.det[i];
          std::printf(
              "    cand %d: %.0f px, %.2f x %.2f m at %.2f m, colour %.2f, shape %d, border %d occl %d, IoU %.3f\n", i,
              d.area_px, d.extent_major_m, d.extent_minor_m, d.depth_m, d.colour_fraction, d.shape_ok, d.at_border,
              d.occluded, iou(f.truth, seg.labels(), seg.labelOf(i)));
        }
        // The objects beside the target (the grasp's clearance): each clutter body within 0.25 m of it and in view
        // matched by one the segmenter sees within its footprint (the visible side's centre lies nearer the camera).
        if (chosen >= 0 && back > 1.5) {
          const vision::Detection& d = c.det[chosen];
          vision::NearbyObjects near;
          seg.nearby(s.sim.bottle_position - f.cam_pos, 0.3, static_cast<int>(d.center_px.x()),
                     static_cast<int>(d.center_px.y()), near);
          for (const sim::RoomBody& b : s.sim.room_scene.bodies) {
            if ((b.pos - s.sim.bottle_position).head<2>().norm() > 0.25 || !b.free) continue;
            const int body = mj_name2id(sim.world().model(), mjOBJ_BODY, b.name.c_str());
            long visible = 0;
            for (int g : f.geom) visible += g >= 0 && sim.world().model()->geom_bodyid[g] == body;
            if (visible < 100) continue;  // hidden behind the target or out of view
            ++neighbours;
            bool found = false;
            for (int i = 0; i < near.count; ++i) {
              found = found || (near.obj[i].centre + f.cam_pos - b.pos).head<2>().norm() < b.footprint_m;
            }
            matched += found;
            if (!found)
              std::printf("    %s (%ld px in view) not among the %d nearby\n", b.name.c_str(), visible, near.count);
          }
        }
        if (f.truth_cut || f.truth_hidden || f.truth_px < 200) continue;
        ++evaluated;
        sum += q;
        sum_colour += q_colour;
        worst = std::min(worst, q);
        below += q < 0.8;
      }
    }
  }
  std::printf("%d frames: mean IoU %.3f, worst %.3f, %d below 0.8 (the colour segmenter's mean %.3f)\n", evaluated,
              sum / std::max(1, evaluated), worst, below, sum_colour / std::max(1, evaluated));
  std::printf("objects beside the target in view: %d of %d seen\n", matched, neighbours);
  EXPECT_GE(evaluated, 40);
  EXPECT_GE(neighbours, 2);
  EXPECT_EQ(matched, neighbours);
  EXPECT_EQ(below, 0);
  EXPECT_EQ(distractor_taken, 0);
}
