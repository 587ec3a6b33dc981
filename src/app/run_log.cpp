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
  o << ",object_base_x_m,object_base_y_m,object_base_z_m\n";
}

void RunLog::row(const sim::Measurements& meas, const RobotModel& model, const ScenarioController& controller,
                 const ActuatorVector& applied) {
  std::ofstream& o = out_;
  const RobotState& st = meas.state;
  const Eigen::Matrix3d& R = model.baseRotation();
  const auto* loco = controller.locomotion();
  o << st.time_s;
  put(o, st.base_pos);
  o << ',' << rollOf(R) << ',' << pitchOf(R) << ',' << headingOf(R);
  put(o, st.base_linvel_world);
  for (int j = 0; j < kNumJoints; ++j) o << ',' << st.q[j];
  for (int a = 0; a < kNumActuators; ++a) o << ',' << applied[a];
  for (int l = 0; l < kNumLegs; ++l) o << ',' << meas.foot_force[l].z();
  put(o, model.toHorizontal(model.wristPosition()));
  put(o, model.toHorizontal(model.eePosition()));
  const arm::ArmReference& aref = controller.armReference();
  put(o, aref.wrist_pos_hf);
  put(o, aref.ee_pos_hf);
  const auto& cmd = controller.command();
  o << ',' << cmd.vx << ',' << cmd.vy << ',' << cmd.yaw_rate << ','
    << (loco ? loco->telemetry().ref.pos.z() : st.base_pos.z());
  for (int l = 0; l < kNumLegs; ++l) o << ',' << (loco ? int(loco->gait().isStance(l)) : 1);
  o << ',' << (loco ? locomotion::toString(loco->telemetry().forces.status) : "none");
  // Wrist point velocity relative to the horizontal frame (paper Fig. 3).
  Jacobian3 J_hf;
  model.horizontalJacobian(model.wristPosition(), model.wristJacobian(), J_hf);
  put(o, J_hf * model.u());
  put(o, aref.q_wr);
  const vision::Detection& det = controller.detection();
  const bool servo = controller.visualServoing() && det.valid;
  o << ',' << int(det.valid) << ',' << (det.valid ? det.center_px.x() : NAN) << ','
    << (det.valid ? det.center_px.y() : NAN) << ',' << (det.valid ? det.depth_m : NAN);
  for (int k = 0; k < 3; ++k) o << ',' << (servo ? controller.ibvs()->error()[k] : NAN);
  put(o, controller.objectWorld());
  put(o, controller.objectBase());
  o << '\n';
}

}  // namespace sag::app
