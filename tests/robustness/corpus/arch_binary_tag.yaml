dt: !!binary aGVsbG8=
