x: &a [*a]
