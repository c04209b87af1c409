# A field of pillars for swarms: 5 x 4 cylinders 2 m apart in a
# 12 m x 10 m, 3 m high room.
name: pillars
seed: 23
rates: {physics_hz: 1000, control_hz: 100}
# Inside the walls: every vehicle of a swarm must start in here.
room: {min_W_m: [-6, -5, 0], max_W_m: [6, 5, 3]}
materials:
  concrete: {restitution: 0.6, friction: 0.7}
  steel: {restitution: 0.7, friction: 0.4}
obstacles:
  - floor: {z_m: 0, material: concrete}
  - ceiling: {z_m: 3, material: concrete}
  - wall: {center_W_m: [6.05, 0, 1.5], half_extents_m: [0.05, 5.1, 1.5], material: concrete}
  - wall: {center_W_m: [-6.05, 0, 1.5], half_extents_m: [0.05, 5.1, 1.5], material: concrete}
  - wall: {center_W_m: [0, 5.05, 1.5], half_extents_m: [6.1, 0.05, 1.5], material: concrete}
  - wall: {center_W_m: [0, -5.05, 1.5], half_extents_m: [6.1, 0.05, 1.5], material: concrete}
  - cylinder: {center_W_m: [-4, -3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-4, -1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-4, 1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-4, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-2, -3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-2, -1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-2, 1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [-2, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [0, -3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [0, -1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [0, 1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [0, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [2, -3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [2, -1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [2, 1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [2, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [4, -3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [4, -1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [4, 1, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
  - cylinder: {center_W_m: [4, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: steel}
