# Issue 27's benchmark: the SAG in 200 generated rooms (docs/rooms.md), six categories, each its own seeds, run on
# the robot's own estimated state (the EKF, the default) with the scenario's settings. Run it with
#   ./build/sag benchmark sag-rooms --jobs 2 --out runs/sag-rooms        (scripts/benchmark-rooms.sh)
# or a short version, --scenes N per category. Each category is a campaign (docs/campaigns.md): --shard and
# --resume as campaigns take them.
benchmark:
  description: "Search, Approach and Grasp in 200 generated rooms: open floor (near, far, behind), an obstacle in the way, a cluttered table, a lying target, a same-colour distractor, dim or tinted light"
  scenario: sag-room
  categories:              # the scenes of each: seeds first_seed .. first_seed + scenes - 1
    open: {scenes: 34, first_seed: 1000}
    obstacle: {scenes: 34, first_seed: 2000}
    clutter: {scenes: 33, first_seed: 3000}
    lying: {scenes: 33, first_seed: 4000}
    distractor: {scenes: 33, first_seed: 5000}
    light: {scenes: 33, first_seed: 6000}
  goal: {overall: 0.90, per_category: 0.80}
  anchor: "a behaviour-tree mobile-grasping study (visibility-aware mobile grasping, Fetch) reports 68.8% on 400 static and 58.0% on dynamic randomised simulated scenes"
