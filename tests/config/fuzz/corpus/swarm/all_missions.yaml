world: w.yaml
geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}
recorder: {restart: never}
verdict: {missed_ticks_max: 3, lost_samples_max: 10, recorder_restarts_max: 1}
expect: {recovered_within_s: 30, max_excursion_m: 0.6, contacts_min: 0, contacts_max: 4, mean_error_m: 0.05, tolerance_m: 0.05, hold_s: 5}
all: {params: {body.L_b_m: 0.35}, restart: on-failure}
types:
  heavy: {params: {body.mass_kg: 0.065}, true: {drag: {linear_Nspm: 0.02}}}
vehicles:
  - {id: 1, start: {p_W_m: [-3, -2, 1], yaw_deg: 30}, mission: {hover: {p_W_m: [-3, -2, 1], yaw_deg: 10}}}
  - id: 2
    type: heavy
    start: {p_W_m: [-1, -2, 1]}
    mission: {circle: {center_W_m: [-1, -1, 1], radius_m: 1, speed_mps: 0.1, plane: xz, start_phase_deg: 90, direction: cw, yaw_deg: 5}}
  - id: 3
    start: {p_W_m: [1, -2, 1]}
    mission: {helix: {center_xy_W_m: [1, -1], radius_m: 0.5, z_start_m: 1, z_end_m: 2, speed_start_mps: 0.05, speed_end_mps: 0.2, duration_s: 30}}
  - id: 4
    start: {p_W_m: [3, -2, 1]}
    mission: {figure_eight: {center_W_m: [3, -1, 1.5], half_width_m: 0.5, half_height_m: 0.3, period_s: 20}}
  - id: 5
    start: {p_W_m: [-3, 1, 1.5]}
    believed: {rotor: {tau_motor_s: 0.05}}
    mission: {waypoints: {points_W_m: [[-3, 1, 1.5], [-2, 1, 1.5]], cruise_speed_mps: 0.2}}
  - id: 6
    start: {p_W_m: [0, 1, 1.5]}
    lift_loss: {at_s: 10, mass_g: 2}
    expect: {contacts_min: 1, hold_s: 0}
    mission: {land: {}}
