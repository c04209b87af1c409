# Three blimps whose agents restart when they die (the supervision check).
world: ../../deploy/worlds/room.yaml
geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}
all: {restart: on-failure}
# The world waits a tick timeout for the killed agent until its restart
# answers: those misses are expected here, not a failure.
verdict: {missed_ticks_max: 100}
vehicles:
  - id: 1
    start: {p_W_m: [-1, 0, 1.2]}
    mission: {circle: {center_W_m: [-2, 0, 1.2], radius_m: 1, speed_mps: 0.2}}
  - id: 2
    start: {p_W_m: [2, -2, 1.0]}
    mission: {hover: {p_W_m: [2, -2, 1.3]}}
  - id: 3
    start: {p_W_m: [2, 2, 1.0]}
    mission:
      waypoints: {points_W_m: [[2, 2, 1.0], [3, 2, 1.5], [3, 1, 1.5]], cruise_speed_mps: 0.2}
