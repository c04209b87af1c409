# Every way a start can miss the fuzz targets' room (swarm_config_fuzz.cpp): outside it,
# below the floor, in the box, in the pillar, a huge balloon, two overlapping.
world: w.yaml
geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}
vehicles:
  - {id: 1, start: {p_W_m: [9999, 0, 1]}}
  - {id: 2, start: {p_W_m: [0, 0, -1]}}
  - {id: 3, start: {p_W_m: [-4, 3, 1]}}
  - {id: 4, start: {p_W_m: [4.5, 3, 1]}}
  - {id: 5, start: {p_W_m: [0, 0, 1.5]}, params: {balloon: {semi_axis_x_m: 10, semi_axis_y_m: 10, semi_axis_z_m: 10}}}
  - {id: 6, start: {p_W_m: [0.1, 0, 1.5]}}
