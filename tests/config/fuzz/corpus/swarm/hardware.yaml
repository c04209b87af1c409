world: w.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - id: 1
    start: {p_W_m: [0, 0, 1]}
    hardware: {uri: radio://0/80/2M/E7E7E7E701, setpoint: full_state, controller: 5, mocap: packed, rigid_body: 7}
  - id: 2
    start: {p_W_m: [1.5, 0, 1]}
    hardware: {uri: udp://127.0.0.1:19850, virtual: true}
  - id: 0
    start: {p_W_m: [-1.5, 0, 1]}
    hardware: {uri: radio://0/80/2M}
