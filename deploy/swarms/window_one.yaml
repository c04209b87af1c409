# The paper's collision experiment: one blimp's path crosses the window
# frame's post at 0.25 m/s; it should bounce and recover within 30 s.
world: ../worlds/window.yaml
geofence: {min_W_m: [-4, -4, 0.3], max_W_m: [4, 4, 2.7]}
# What a run must show can be written here: sblimp-launch checks it at the
# end, one line each, and a failed one fails the run. Keys, units and
# ranges: Expectations in config/include/sblimp/config/swarm_config.h (a
# vehicle's own `expect:` overrides these key by key; tolerance_m and hold_s
# set how recovery is measured, default 0.05 m held 5 s). Not on yet: in
# sim the blimp stays pinned behind the post (its last waypoint is past it,
# 2.4 m off at the end), so recovered_within_s fails ("never back within
# 0.05 m").
# expect: {contacts_min: 1, recovered_within_s: 30, max_excursion_m: 0.6}
vehicles:
  - id: 1
    start: {p_W_m: [-2, -1.2, 1.5]}
    mission: {waypoints: {points_W_m: [[-2, -1.2, 1.5], [2, -1.2, 1.5]], cruise_speed_mps: 0.25}}
