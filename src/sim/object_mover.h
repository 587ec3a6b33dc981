// ObjectMover: a person's hand that picks the target object up and puts it somewhere else during a run,
// physically. The hand is a mocap body ("carrier": no collision geom, an invisible site) that holds the object
// (a free body) through a weld equality ("carry_bottle") that is off between moves. Nothing writes the
// object's qpos or qvel: the weld's constraint force moves it, and contacts hold it once it is let go.
//
// One move, world frame, p0 the object's position when the move starts:
//   t = start_s                 carrier -> object pose (mocap_pos/quat), weld on with the relative pose of that
//                               instant (eq_data), so the object does not jump;
//   up                          p0 -> (p0.x, p0.y, h),            h = max(p0.z, to.z) + lift_m
//   across                      -> (to.x, to.y, h)
//   down                        -> to                             (the object's body origin ends at `to`)
//   t = start_s + duration_s    weld off; the carrier stays where it let go (it touches nothing).
// Each leg is a minimum-jerk segment (zero velocity and acceleration at its ends), its duration proportional
// to its length (all three reach the same peak speed 1.875 L/duration_s, L the whole path). The carrier keeps
// the orientation the object had at the start.
//
// MuJoCo 2.2 keeps eq_active and eq_data in mjModel (mjData has no eq_active before 3.0), so update() needs the
// mutable model; World, the owner of both, calls it once per physics step, before mj_step.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <mujoco/mujoco.h>

namespace sag::sim {

struct ObjectMove {
  double start_s = 0;     // sim time the hand takes the object [s]
  double duration_s = 0;  // from taking it to letting it go [s]
  Eigen::Vector3d to = Eigen::Vector3d::Zero();  // where the object's body origin is put, world [m]
  double lift_m = 0.15;   // clearance above the higher of start and goal [m]
};

// Sets a weld's eq_data so that it holds body2 at its present pose relative to body1 (zero constraint error):
// MuJoCo 2.2's layout (engine_core_constraint.c, mjEQ_WELD): data[0..2] the anchor in body2's frame (set to
// body2's origin, 0), data[3..5] the point of body1's frame the anchor is held at, R1^T (p2 - p1), data[6..9]
// the relative orientation q1^-1 q2 (the error is the axis part of q2^-1 q1 relpose). data[10], the torque
// scale, is kept. Poses are world frame (xpos/xquat or qpos of a free body).
void setWeldRelativePose(mjtNum* eq_data, const mjtNum p1[3], const mjtNum q1[4], const mjtNum p2[3],
                         const mjtNum q2[4]);

class ObjectMover {
 public:
  // Names: the carrier (a mocap body), the weld (body1 = carrier, body2 = object) and the object (a free
  // body). Throws InputError naming the element that is missing or of the wrong kind.
  ObjectMover(const mjModel* m, const std::string& carrier_body, const std::string& weld,
              const std::string& object_body);

  // Moves run in the order given and may not overlap. Throws InputError for a non-finite value, a duration
  // <= 0, a negative lift or a move that starts before the previous one ends.
  void addMove(const ObjectMove& move);

  // (t, object qpos, carrier mocap pose) => (carrier mocap_pos/mocap_quat, weld eq_active/eq_data)
  // Call once per physics step, before mj_step. Allocates nothing.
  void update(mjModel* m, mjData* d, double t);

  bool carrying() const { return carrying_; }
  int movesDone() const { return next_; }

 private:
  struct Path {
    Eigen::Vector3d p[4];  // start, top of the lift, above the goal, goal
    double t_end[3] = {0, 0, 0};  // end of each leg, from the move's start [s]
  };
  void takeObject(mjModel* m, mjData* d, const ObjectMove& move);
  Eigen::Vector3d carrierPosition(double s) const;  // s: time since the move's start
  void releaseObject(mjModel* m);

  int carrier_body_ = -1, mocap_ = -1, weld_ = -1, object_body_ = -1, object_qpos_adr_ = -1;
  std::vector<ObjectMove> moves_;
  int next_ = 0;  // the move under way or the next one
  bool carrying_ = false;
  Path path_;
};

}  // namespace sag::sim
