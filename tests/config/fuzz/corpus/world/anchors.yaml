name: anchors
materials: {c: &m {restitution: 0.5, friction: 0.5}}
obstacles:
  - floor: &f {z_m: 0, material: *m}
  - floor: *f
  - ceiling: {<<: *f, z_m: 3}
  - box: &b {center_W_m: &p [0, 0, 1], half_extents_m: *p, material: c}
