# Three real blimps on one Crazyradio: at 100 Hz setpoints and poses each,
# with the log blocks' downlink, more than a Crazyradio PA carries.
world: ../../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E701}}
  - {id: 2, start: {p_W_m: [1, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E702}}
  - {id: 3, start: {p_W_m: [2, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E703}}
