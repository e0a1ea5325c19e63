elements: !!set {a, b}
