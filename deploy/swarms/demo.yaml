# The README's main job: eight blimps in the room (floor, ceiling, four
# walls), in lockstep: two circles at the paper's 0.1 m/s and one at
# 0.31 m/s, a helix whose speed ramps up while it climbs, a waypoint
# patrol and a hover. One blimp carries 2 g more than its agent believes,
# and one loses 2 g of lift to a helium leak at 40 s; both are absorbed by
# the agent's lift estimate. Two more cross the room above the others at
# the paper's collision speed of 0.25 m/s, one 2 s behind the other:
# their balloons collide over the middle at about 9 s, bounce, and both
# are back on their paths within 30 s (the report's recovery table).
world: ../worlds/room.yaml
geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}
all:
  params: {body.L_b_m: 0.35}
  restart: on-failure
types:
  laden: {true: {body.mass_kg: 0.062}}
vehicles:
  - id: 1
    start: {p_W_m: [-2, -1.5, 1.0]}
    mission: {circle: {center_W_m: [-3, -1.5, 1.0], radius_m: 1, speed_mps: 0.1}}
  - id: 2
    start: {p_W_m: [4, -1.5, 1.0]}
    mission: {circle: {center_W_m: [3, -1.5, 1.0], radius_m: 1, speed_mps: 0.1, direction: cw}}
  - id: 3
    start: {p_W_m: [-2, 1.5, 1.8]}
    mission: {circle: {center_W_m: [-3, 1.5, 1.8], radius_m: 1, speed_mps: 0.31}}
  - id: 4
    type: laden
    start: {p_W_m: [1, 0, 0.6]}
    mission:
      helix: {center_xy_W_m: [0, 0], radius_m: 1, z_start_m: 0.6, z_end_m: 1.6,
              speed_start_mps: 0.05, speed_end_mps: 0.3, duration_s: 60}
  - id: 5
    start: {p_W_m: [2, 1.5, 2.0]}
    mission:
      waypoints: {points_W_m: [[2, 1.5, 2.0], [3.5, 1.5, 2.0], [3.5, 2.8, 1.5], [2, 2.8, 1.5]],
                  cruise_speed_mps: 0.15}
  - id: 6
    start: {p_W_m: [0, -2.8, 1.2]}
    lift_loss: {at_s: 40, mass_g: 2}
    mission: {hover: {p_W_m: [0, -2.8, 1.2]}}
  - id: 7
    start: {p_W_m: [-2.5, 0, 2.3]}
    mission: {waypoints: {points_W_m: [[-2.5, 0, 2.3], [2.5, 0, 2.3]], cruise_speed_mps: 0.25}}
    expect: {contacts_min: 1, recovered_within_s: 30}
  - id: 8
    start: {p_W_m: [0, -3, 2.3]}
    mission: {waypoints: {points_W_m: [[0, -3, 2.3], [0, 2.5, 2.3]], cruise_speed_mps: 0.25}}
    expect: {contacts_min: 1, recovered_within_s: 30}
