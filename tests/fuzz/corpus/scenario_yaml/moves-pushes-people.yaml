scenario:
  description: "every structured key: moves, pushes, people, throws"
  controller: locomotion
  duration_s: 3
objects:
  moves: [{start_s: 1, duration_s: 0.5, to: [1.0, 1.73, 0.6], lift_m: 0.1}]
  stool2_position: [1.0, 1.73]
pushes:
  - {body: trunk, force: [0, 100, 0], start_s: 1.0, duration_s: 0.2}
  - {site: forearm, force: [0, 0, -8], start_s: 2.0, duration_s: 0.2}
people:
  - name: person1
    body: [{t_s: 0, x: 2.5, y: 0.5, yaw_deg: 180}, {t_s: 2, x: 2.0, y: 0.5, yaw_deg: 170}]
    hand: [{t_s: 0, pos: [0.3, -0.2, 1.1]}]
    holds_object: true
    release_on_grasp: false
    catch_radius_m: 0.15
    pushes: [{start_s: 1.5, move: [0, 1, 0]}]
  - name: person2
    body: [{t_s: 0, x: 2.5, y: -1.5, yaw_deg: 90}]
    hand: [{t_s: 0, pos: [0.3, 0.2, 1.1]}]
throws:
  count: 2
  from: person1
  to: person2
success:
  checks: [height, tilt, recovered]
