# YAML anchors and aliases: one value for several keys.
arm:
  shelbow_kp: &kp [200.0, 50.0, 50.0]
  shelbow_stiff_kp: *kp
  mode: &m velocity
vision: {enabled: true}
camera:
  enabled: true
