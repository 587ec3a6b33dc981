# Paper Sec. V-C: a bottle thrown between two people. Two people stand about 2.5 m in front of the robot,
# facing each other with their hands 2.5 m apart; person1 holds the bottle. The robot runs SAG (config/trees/
# sag.xml) and finds the bottle in person1's hand; at throws.start_s person1 throws it to person2 along a
# ballistic arc (throws.*: 0.60 s of flight, apex 0.44 m above the release, 4.2 m/s across the view); person2
# catches it (weld on within 5 cm of the hand) and holds it out still; the robot approaches and takes it from
# the hand (person2 lets go when both gripper pads touch the bottle), then lifts it.
# The robot keeps the bottle in view through the throw: in_view_fraction_flight, feature_err_*_flight.
# vision.target_feedforward (beyond the paper, off by default) feeds the bottle's predicted image motion
# forward in the IBVS; throws.caught: false makes person2 miss (SAG then looks for the bottle on the floor).
scenario:
  description: "A bottle thrown between two people: SAG tracks the flight and takes it from the catcher's hand"
  duration_s: 90.0
  controller: locomotion
locomotion:
  gait:
    start_s: -1.0          # the tree starts and stops the trot
robot:
  base_yaw_deg: 24.0       # facing person1's hand (the throw line then runs across the view, left to right)
objects:
  stool_position: [5.0, 5.0]        # no stool: the bottle is in a hand
  bottle_position: [2.8, 1.25, 1.11]   # in person1's hand (People places it there)
arm:
  mode: impedance
  shelbow_kd: [20.0, 15.0, 15.0]    # as sag-bottle (docs/deviations.md)
behaviour:
  kind: tree
  tree: config/trees/sag.xml
people:
  - name: person1
    body: [{t_s: 0.0, x: 3.0, y: 1.70, yaw_deg: -90.0}]
    hand: [{t_s: 0.0, pos: [0.45, -0.20, 1.05]}]   # the right hand, clear of the hips for the throw
    holds_object: true
  - name: person2
    body: [{t_s: 0.0, x: 3.0, y: -1.70, yaw_deg: 90.0}]
    # Catches at chest height, then holds the bottle out lower for the robot (the grasp comes from above).
    hand: [{t_s: 0.0, pos: [0.45, -0.20, 1.05]}, {t_s: 6.0, pos: [0.45, -0.20, 1.05]},
           {t_s: 7.5, pos: [0.45, -0.20, 0.80]}]
throws:
  count: 1
  start_s: 3.0             # soon after the robot has found the bottle (it is then about 2.4 m away)
video:
  azimuth_deg: 15.0        # from behind the robot: the people and the flight ahead of it
  elevation_deg: -25.0
success:
  checks: [grasped, behaviour]
