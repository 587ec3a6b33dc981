#include "app/run_log.h"

#include <cmath>

#include "common/math.h"

namespace sag::app {

namespace {
void put(std::ofstream& o, const Eigen::Vector3d& v) { o << ',' << v.x() << ',' << v.y() << ',' << v.z(); }
}  // namespace

RunLog::RunLog(const std::string& path) : out_(path) {
  std::ofstream& o = out_;
  o << "t_s,base_x_m,base_y_m,base_z_m,roll_rad,pitch_rad,yaw_rad,base_vx_mps,base_vy_mps,base_vz_mps";
  for (const auto& n : kJointNames) o << ",q_" << n;
  for (const auto& n : kActuatorNames) o << ",tau_" << n;
  for (const auto& n : kLegNames) o << ",fz_" << n << "_N";
  o << ",wrist_hf_x_m,wrist_hf_y_m,wrist_hf_z_m,ee_hf_x_m,ee_hf_y_m,ee_hf_z_m";
  o << ",wrist_ref_hf_x_m,wrist_ref_hf_y_m,wrist_ref_hf_z_m,ee_ref_hf_x_m,ee_ref_hf_y_m,ee_ref_hf_z_m";
  o << ",cmd_vx_mps,cmd_vy_mps,cmd_yaw_rate_radps,ref_z_m";
  for (const auto& n : kLegNames) o << ",stance_" << n;
  o << ",qp_status,wrist_hf_vx_mps,wrist_hf_vy_mps,wrist_hf_vz_mps,qref_J5,qref_J6,qref_J7";
  o << ",det_valid,det_u_px,det_v_px,det_depth_m,feature_x,feature_y,feature_roll,object_x_m,object_y_m,object_z_m";
  o << ",object_base_x_m,object_base_y_m,object_base_z_m,object_true_x_m,object_true_y_m,object_true_z_m";
  for (const char* p : {"person1", "person2"}) {
    o << ',' << p << "_x_m," << p << "_y_m," << p << "_hand_x_m," << p << "_hand_y_m," << p << "_hand_z_m";
  }
  o << ",push_active,interaction_force_N,interaction_fx_N,interaction_fy_N,interaction_fz_N,forearm_disp_m";
  o << ",object_in_flight,phase\n";
}

void RunLog::row(const TickRecord& r) {
  std::ofstream& o = out_;
  const RobotState& st = r.state;
  const Eigen::Matrix3d& R = r.R_base;
  o << st.time_s;
  put(o, st.base_pos);
  o << ',' << rollOf(R) << ',' << pitchOf(R) << ',' << headingOf(R);
  put(o, st.base_linvel_world);
  for (int j = 0; j < kNumJoints; ++j) o << ',' << st.q[j];
  for (int a = 0; a < kNumActuators; ++a) o << ',' << r.applied[a];
  for (int l = 0; l < kNumLegs; ++l) o << ',' << r.foot_force[l].z();
  put(o, r.wrist_hf);
  put(o, r.ee_hf);
  const arm::ArmReference& aref = r.wbc.arm_ref;
  put(o, aref.wrist_pos_hf);
  put(o, aref.ee_pos_hf);
  const auto& cmd = r.references.base;
  o << ',' << cmd.vx << ',' << cmd.vy << ',' << cmd.yaw_rate << ','
    << (r.wbc.has_qp ? r.wbc.base_ref.pos.z() : st.base_pos.z());
  for (int l = 0; l < kNumLegs; ++l) o << ',' << (r.wbc.has_qp ? int(r.wbc.stance[l]) : 1);
  o << ',' << (r.wbc.has_qp ? locomotion::toString(r.wbc.qp_status) : "none");
  put(o, r.wrist_vel_hf);  // relative to the horizontal frame (paper Fig. 3)
  put(o, aref.q_wr);
  const vision::Detection& det = r.perception.det;
  const bool servo = r.wbc.servoing && det.valid;
  o << ',' << int(det.valid) << ',' << (det.valid ? det.center_px.x() : NAN) << ','
    << (det.valid ? det.center_px.y() : NAN) << ',' << (det.valid ? det.depth_m : NAN);
  for (int k = 0; k < 3; ++k) o << ',' << (servo ? r.wbc.feature_error[k] : NAN);
  put(o, r.perception.object_world);
  put(o, r.perception.object_base);
  put(o, r.object_truth_world);
  const PeopleRecord& pr = r.people;
  for (int i = 0; i < PeopleRecord::kMax; ++i) {
    if (i < pr.count) {
      o << ',' << pr.body[i].x() << ',' << pr.body[i].y();
      put(o, pr.hand[i]);
    } else {
      o << ",nan,nan,nan,nan,nan";
    }
  }
  const Eigen::Vector3d f_base = R.transpose() * pr.push_force;  // the trunk frame: the pushes' axes
  o << ',' << int(pr.push_on) << ',' << pr.push_force.norm();
  put(o, f_base);
  o << ',' << pr.push_disp_m << ',' << int(pr.object_in_flight);
  o << ',' << r.phase << '\n';
}

void deriveFromModel(const RobotModel& model, TickRecord& r) {
  r.R_base = model.baseRotation();
  r.tilt_deg = tiltOf(r.R_base) * 180.0 / M_PI;
  r.wrist_hf = model.toHorizontal(model.wristPosition());
  r.ee_hf = model.toHorizontal(model.eePosition());
  Jacobian3 J_hf;
  model.horizontalJacobian(model.wristPosition(), model.wristJacobian(), J_hf);
  r.wrist_vel_hf = J_hf * model.u();
}

}  // namespace sag::app
