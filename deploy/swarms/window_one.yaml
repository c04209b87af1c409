# A collision-recovery test, as a user writes one: the paper's window
# experiment. One blimp flies a straight path through the window at the
# paper's 0.25 m/s, 0.45 m off the opening's centre line, so its 0.8 m
# balloon strikes the frame's edge (the opening is 1.4 m wide); it
# bounces, passes, and must be back on its path within the paper's 30 s.
#
#   sblimp-launch deploy/swarms/window_one.yaml --headless --duration 60 --junit window.xml
#
# prints each expectation with what the run measured; a failed one fails
# the run's verdict (exit 1) and is a failed testcase in window.xml.
world: ../worlds/window.yaml
geofence: {min_W_m: [-4, -4, 0.3], max_W_m: [4, 4, 2.7]}
expect:
  contacts_min: 1            # it must hit the frame: a test that never collides proves nothing
  recovered_within_s: 30     # [s] back within tolerance_m of its reference, and staying there for hold_s
  max_excursion_m: 0.6       # [m] thrown no further than this off its reference
  mean_error_m: 0.05         # [m] over the whole run (after the first 5 s)
  tolerance_m: 0.05          # [m] what "back on its path" means (the default)
  hold_s: 5                  # [s] for how long it must stay back (the default)
vehicles:
  - id: 1
    start: {p_W_m: [-2.5, 0.45, 1.5]}
    mission: {waypoints: {points_W_m: [[-2.5, 0.45, 1.5], [3, 0.45, 1.5]], cruise_speed_mps: 0.25}}
