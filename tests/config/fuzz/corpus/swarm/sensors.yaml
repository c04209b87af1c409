world: w.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
all:
  sensors: {mocap: {position_noise_m: 0.001, attitude_noise_deg: 0.2}}
types:
  noisy: {sensors: {imu: {gyro_noise_radps: 0.01, accel_noise_mps2: 0.1, gyro_bias_walk_radps_per_sqrts: 0.0002}}}
vehicles:
  - id: 1
    type: noisy
    start: {p_W_m: [0, 0, 1]}
    sensors: {imu: {gyro_noise_radps: 0.005}}
  - id: 2
    start: {p_W_m: [1.5, 0, 1]}
    hardware: {uri: udp://127.0.0.1:19850, virtual: firmware}
