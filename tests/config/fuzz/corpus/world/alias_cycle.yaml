size_m: &a {x: *a}
