# Issue 27: the SAG in a room drawn from the run's seed (docs/rooms.md): the target on a stool or a table,
# upright or lying, obstacles between the robot and it, clutter and a same-colour distractor on the table, dim or
# tinted light. `--seed N` draws room N; `--set scene.category=NAME` draws it from one category. The behaviour
# tree and its gains are sag-bottle's; the detector is the depth segmentation (docs/rooms.md).
scenario:
  description: "SAG in a generated room: the target, obstacles, clutter and light drawn from the seed"
  duration_s: 180.0
  controller: locomotion
scene:
  generate: true
  category: any
locomotion:
  gait:
    start_s: -1.0          # the tree starts and stops the trot
arm:
  mode: impedance
  shelbow_kd: [20.0, 15.0, 15.0]   # as sag-bottle (docs/deviations.md)
vision:
  detector: depth          # the objects segmented from depth, scored by colour and shape: a lying target is seen
                           #   and grasped across its axis (the paper's colour detector: --set vision.detector=color)
behaviour:
  kind: tree
  tree: config/trees/sag.xml
success:
  checks: [grasped, behaviour, no_collision]
