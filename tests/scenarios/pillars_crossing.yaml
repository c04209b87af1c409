# Ten blimps on crossing circles among the pillars: five pairs of 1.2 m
# circles centred on pillars 2 m apart, flown counter-clockwise at the
# paper's 0.1 m/s and phased so each pair meets where its circles cross
# (generated; one lap is 75 s). Every blimp must collide, recover within
# 30 s, stay in the room and keep its motors on.
world: ../../deploy/worlds/pillars.yaml
geofence: {min_W_m: [-5.5, -4.5, 0.3], max_W_m: [5.5, 4.5, 2.7]}
expect: {contacts_min: 1, recovered_within_s: 30, max_excursion_m: 1.5}
vehicles:
  - id: 1
    start: {p_W_m: [-3.819, -4.186, 1.5]}
    mission: {circle: {center_W_m: [-4, -3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: -81.30}}
  - id: 2
    start: {p_W_m: [-3.163, -2.706, 1.5]}
    mission: {circle: {center_W_m: [-2, -3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: 165.81}}
  - id: 3
    start: {p_W_m: [2.181, -4.186, 1.5]}
    mission: {circle: {center_W_m: [2, -3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: -81.30}}
  - id: 4
    start: {p_W_m: [2.837, -2.706, 1.5]}
    mission: {circle: {center_W_m: [4, -3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: 165.81}}
  - id: 5
    start: {p_W_m: [-3.819, 1.814, 1.5]}
    mission: {circle: {center_W_m: [-4, 3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: -81.30}}
  - id: 6
    start: {p_W_m: [-3.163, 3.294, 1.5]}
    mission: {circle: {center_W_m: [-2, 3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: 165.81}}
  - id: 7
    start: {p_W_m: [2.181, 1.814, 1.5]}
    mission: {circle: {center_W_m: [2, 3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: -81.30}}
  - id: 8
    start: {p_W_m: [2.837, 3.294, 1.5]}
    mission: {circle: {center_W_m: [4, 3, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: 165.81}}
  - id: 9
    start: {p_W_m: [1.186, -0.819, 1.5]}
    mission: {circle: {center_W_m: [0, -1, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: 8.70}}
  - id: 10
    start: {p_W_m: [-0.294, -0.163, 1.5]}
    mission: {circle: {center_W_m: [0, 1, 1.5], radius_m: 1.2, speed_mps: 0.1, start_phase_deg: -104.19}}
