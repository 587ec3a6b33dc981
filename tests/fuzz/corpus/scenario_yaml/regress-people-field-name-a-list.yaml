people:
  - name: person1
    body: [{t_s: 0, x: 2.5, y: 0.5, yaw_deg: 180}]
    hand: [{t_s: 0, pos: [0.3, -0.2, 1.1]}]
    ? [pushes]
