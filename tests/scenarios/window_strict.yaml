# The paper's window (deploy/swarms/window_one.yaml) with an expectation
# the blimp cannot meet: back on its path within 2 s of hitting the frame.
# Scenario.AnUnmetRecoveryExpectationFailsTheRun: the run must fail.
world: ../../deploy/worlds/window.yaml
geofence: {min_W_m: [-4, -4, 0.3], max_W_m: [4, 4, 2.7]}
expect: {contacts_min: 1, recovered_within_s: 2}
vehicles:
  - id: 1
    start: {p_W_m: [-2.5, 0.45, 1.5]}
    mission: {waypoints: {points_W_m: [[-2.5, 0.45, 1.5], [3, 0.45, 1.5]], cruise_speed_mps: 0.25}}
