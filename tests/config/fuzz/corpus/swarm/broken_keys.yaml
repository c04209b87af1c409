world: w.yaml
world: other.yaml
geofence: {min_W_m: [3, 3, 3], max_W_m: [-3, -3, -3]}
vehicles:
  - {id: 1, id: 1.5, start: {p_W_m: [0, 0]}, lift_loss: {at_s: -1, mass_g: -100}}
  - {id: 70000, start: {p_W_m: [.nan, .inf, 1e308]}, mission: {warp: {}}}
  - {[1, 2]: 3, ? {a: 1} : b, start: 1}
  - id: 2
    params: {body: {mass_kg: -1, nosuch: 2}, balloon.semi_axis_z_m: 0.001}
    mission: {circle: {center_W_m: [0, 0, 1], radius_m: 1e9, speed_mps: 1e300}, hover: {p_W_m: [0, 0, 1]}}
