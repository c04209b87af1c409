name: broken
name: twice
rates: {physics_hz: 240, control_hz: 7}
room: {min_W_m: [1, 1, 1], max_W_m: [0, 0, 0]}
gusts: {sigma_W_mps: [-1, 0, 1e308], correlation_s: 0}
sensors: {mocap: {rate_hz: -120, latency_ms: 900}, imu: {profile: fast}, lidar: {}}
watchdog: {level_after_ms: 500, stop_after_ms: 400}
materials: {m: {restitution: 1.5, friction: -1}}
obstacles:
  - box: {center_W_m: [0, 0, 1], half_extents_m: [1, -1, 0], material: m}
  - cylinder: {center_W_m: [.nan, 0, 1], radius_m: -0.1, half_height_m: 1e9, material: nosuch}
  - window: {center_W_m: [0, 0, 1], width_m: 1, height_m: 1, thickness_m: 0.1, opening_width_m: 2, opening_height_m: 0.5, material: {restitution: 1, friction: 1}}
  - {floor: {z_m: 0}, ceiling: {z_m: 3}}
  - tree: {height_m: 3}
