# Refused before anything flies (exit 2, tests/physics/CMakeLists.txt and
# tests/tools/CMakeLists.txt): vehicle 2's balloon overlaps vehicle 1's.
world: ../../../../deploy/worlds/room.yaml
geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}
vehicles:
  - id: 1
    start: {p_W_m: [0, 0, 1.2]}
  - id: 2
    start: {p_W_m: [0.3, 0, 1.2]}
