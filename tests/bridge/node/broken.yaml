# A swarm file with a mistake: the hardware key is misspelt.
world: ../../../deploy/worlds/empty.yaml
geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}
vehicles:
  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E701, setpiont: full_state}}
