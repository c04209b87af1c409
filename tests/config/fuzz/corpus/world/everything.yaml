name: everything
seed: 5
rates: {physics_hz: 500, control_hz: 50}
room: {min_W_m: [-6, -5, 0], max_W_m: [6, 5, 3]}
wind_W_mps: [0.1, -0.1, 0]
gusts: {sigma_W_mps: [0.05, 0.05, 0.01], correlation_s: 2, step_ms: 10}
sensors:
  mocap: {rate_hz: 120, position_noise_m: 0.0005, attitude_noise_deg: 0.1, latency_ms: 8, dropout_probability: 0.01, position_bias_W_m: [0.001, 0, 0]}
  imu: {profile: radio, rate_hz: 100, gyro_noise_radps: 0.001, accel_noise_mps2: 0.01, gyro_bias_walk_radps_per_sqrts: 1e-5, initial_gyro_bias_B_radps: [0, 0, 0.001], accel_bias_B_mps2: [0, 0, 0], latency_ms: 5, dropout_probability: 0}
watchdog: {level_after_ms: 500, stop_after_ms: 2000}
materials:
  concrete: {restitution: 0.6, friction: 0.7}
obstacles:
  - floor: {z_m: 0, material: concrete}
  - ceiling: {z_m: 3, material: {restitution: 0.5, friction: 0.5}}
  - box: {center_W_m: [2, 2, 1], half_extents_m: [0.5, 0.5, 1], yaw_deg: 30, material: concrete}
  - wall: {center_W_m: [6.05, 0, 1.5], half_extents_m: [0.05, 5.1, 1.5], material: concrete}
  - cylinder: {center_W_m: [-2, -2, 1.5], radius_m: 0.1, half_height_m: 1.5, material: concrete}
  - window: {center_W_m: [0, 0, 1.5], yaw_deg: 90, width_m: 6, height_m: 3, thickness_m: 0.05, opening_width_m: 1.4, opening_height_m: 1.2, opening_center_y_m: 0.5, opening_center_z_m: -0.2, material: concrete}
