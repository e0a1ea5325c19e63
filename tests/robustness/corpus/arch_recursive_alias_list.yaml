elements: &a [*a]
