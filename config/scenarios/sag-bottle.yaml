# Paper Sec. V-B: the SAG of a bottle on a stool, out of the initial camera view. The behaviour tree
# (config/trees/sag.xml) searches with the arm (and turns the base if it must), approaches while the wrist
# visual-servoes at the paper's gains, and grasps open loop from the object's 3-D position.
# Placement: objects.stool_position / objects.bottle_position and robot.base_yaw_deg (default: 2.5 m away,
# 120 deg to the left of the heading).
scenario:
  description: "SAG of a bottle out of view: Search, Approach and Grasp driven by the behaviour tree"
  duration_s: 120.0
  controller: locomotion
locomotion:
  gait:
    start_s: -1.0          # the tree starts and stops the trot
objects:
  stool_position: [-1.25, 2.165]
  bottle_position: [-1.25, 2.165, 0.60]
arm:
  mode: impedance
  # The paper's Approach gains K_p^sh = 50 N/m on y and z; the damping raised from 5 to 15 N s/m as in the
  # other vision scenarios (no joint friction in the model, docs/deviations.md).
  shelbow_kd: [20.0, 15.0, 15.0]
behaviour:
  kind: tree
  tree: config/trees/sag.xml
success:
  checks: [grasped, behaviour]
