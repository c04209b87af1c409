# A 10 m x 8 m room, 3 m high: floor, ceiling and four walls. Coefficients
# are per body; Bullet multiplies a blimp's (Mylar, 0.8 by default) with
# the obstacle's.
name: room
seed: 7
rates: {physics_hz: 1000, control_hz: 100}
# Inside the walls: every vehicle of a swarm must start in here.
room: {min_W_m: [-5, -4, 0], max_W_m: [5, 4, 3]}
wind_W_mps: [0, 0, 0]
materials:
  concrete: {restitution: 0.6, friction: 0.7}
  drywall: {restitution: 0.5, friction: 0.5}
obstacles:
  - floor: {z_m: 0, material: concrete}
  - ceiling: {z_m: 3, material: drywall}
  - wall: {center_W_m: [5.05, 0, 1.5], half_extents_m: [0.05, 4.1, 1.5], material: drywall}
  - wall: {center_W_m: [-5.05, 0, 1.5], half_extents_m: [0.05, 4.1, 1.5], material: drywall}
  - wall: {center_W_m: [0, 4.05, 1.5], half_extents_m: [5.1, 0.05, 1.5], material: drywall}
  - wall: {center_W_m: [0, -4.05, 1.5], half_extents_m: [5.1, 0.05, 1.5], material: drywall}
