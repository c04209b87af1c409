# Two real vehicles tracked as one rigid body: sblimp-mocap refuses it.
world: ../../../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - id: 1
    start: {p_W_m: [0, 0, 1], yaw_deg: 0}
    hardware: {uri: radio://0/80/2M/E7E7E7E701, rigid_body: 4}
  - id: 4
    start: {p_W_m: [1, 0, 1], yaw_deg: 0}
    hardware: {uri: radio://0/80/2M/E7E7E7E704}
