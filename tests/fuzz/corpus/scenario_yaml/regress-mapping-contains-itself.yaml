scenario: &a {x: *a}
