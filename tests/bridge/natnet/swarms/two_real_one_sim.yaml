# sblimp-mocap run tests: vehicles 1 and 2 are real (rigid bodies 5 and 2,
# the default for 2); vehicle 3 is simulated and vehicle 6 a virtual
# Crazyflie in sblimp-sim's world: neither gets mocap from NatNet.
world: ../../../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - id: 1
    start: {p_W_m: [0, 0, 1], yaw_deg: 0}
    hardware: {uri: radio://0/80/2M/E7E7E7E701, rigid_body: 5}
  - id: 2
    start: {p_W_m: [1, 0, 1], yaw_deg: 0}
    hardware: {uri: radio://0/80/2M/E7E7E7E702}
  - id: 3
    start: {p_W_m: [2, 0, 1], yaw_deg: 0}
  - id: 6
    start: {p_W_m: [3, 0, 1], yaw_deg: 0}
    hardware: {uri: "udp://127.0.0.1:19850", virtual: true, rigid_body: 6}
