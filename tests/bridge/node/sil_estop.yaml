# Software in the loop: one blimp (e-stop case) whose Crazyflie is virtual. sblimp-sim
# hosts the firmware on udp://127.0.0.1:19951 and flies its blimp in the
# world; sblimp-bridge links it to the agent's velocity setpoints and the
# world's motion capture, as it would a real one over a Crazyradio.
world: ../../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - id: 1
    start: {p_W_m: [0.5, 0, 1], yaw_deg: 0}
    mission: {circle: {center_W_m: [0, 0, 1], radius_m: 0.5, speed_mps: 0.1}}
    hardware: {uri: "udp://127.0.0.1:19951", virtual: true, setpoint: velocity_world}
