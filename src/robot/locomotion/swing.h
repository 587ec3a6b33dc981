// Swing-foot trajectories and footholds (paper, Sec. II-C; Reactive Control Framework style).
#pragma once

#include <Eigen/Dense>

namespace sag::locomotion {

struct SwingParams {
  double height_m = 0.10;          // apex above the straight line from liftoff to touchdown [m]
  double late_search_speed = 0.3;  // downward speed of a foot still looking for the ground [m/s]
};

// Position and velocity of the foot along its swing, world frame.
struct SwingPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

// s in [0, 1] is the swing progress and T the swing duration [s]. Horizontal and vertical interpolation use
// a minimum-jerk profile (zero velocity and acceleration at both ends) and the apex is a 16 s^2 (1-s)^2 bump.
// The target may move during the swing (footholds are replanned): the profile blends towards it.
SwingPoint swingPoint(const Eigen::Vector3d& liftoff, const Eigen::Vector3d& target, double s, double T,
                      const SwingParams& p);
// A foot that has not found the ground at the end of its swing keeps going down at late_search_speed.
SwingPoint lateSearchPoint(const Eigen::Vector3d& target, double t_late, const SwingParams& p);

struct FootholdParams {
  double capture_gain = 1.0;  // gain on the capture-point term sqrt(z/g) (v - v_d)
  double max_step_m = 0.35;   // bound on the foothold's distance from its nominal place [m]
};

// Foothold heuristic, horizontal frame (paper Sec. II-D; Raibert/capture point):
//   p_f = p_nominal + v_d T_st / 2 + k sqrt(z/g) (v - v_d),
// with the nominal foot place rotated by the heading the base will have turned at mid-stance, and the base
// displacement until touchdown added in the world. Returns the world foothold (z = ground_z).
Eigen::Vector3d foothold(const Eigen::Vector3d& base_pos, double heading, const Eigen::Vector2d& nominal_hf,
                         const Eigen::Vector2d& v_hf, const Eigen::Vector2d& v_des_hf, double yaw_rate_des,
                         double time_to_touchdown, double stance_duration, double base_height, double ground_z,
                         const FootholdParams& p);

}  // namespace sag::locomotion
