world: w.yaml
geofence: &fence {min_W_m: [-3, -3, 0.3], max_W_m: [3, 3, 3]}
all: &layer {params: {body.mass_: *layer, restart:*never}}
vehicles:
  - &v {id: 1, type: t, start: {p_W_m: [0, 0, 1]}}
  - {<<: *v, id: 2}
  - *v
