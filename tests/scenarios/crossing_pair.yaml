# Two blimps on crossing paths at the paper's 0.25 m/s, one 2 s behind the
# other: their balloons collide near the crossing, and both must recover.
world: ../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-4, -4, 0.3], max_W_m: [4, 4, 2.7]}
expect: {contacts_min: 1, recovered_within_s: 30, max_excursion_m: 1.0}
vehicles:
  - id: 1
    start: {p_W_m: [-3, 0, 1.5]}
    mission: {waypoints: {points_W_m: [[-3, 0, 1.5], [3, 0, 1.5]], cruise_speed_mps: 0.25}}
  - id: 2
    start: {p_W_m: [0, -3.5, 1.5]}
    mission: {waypoints: {points_W_m: [[0, -3.5, 1.5], [0, 3, 1.5]], cruise_speed_mps: 0.25}}
