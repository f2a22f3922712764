duration: !!str 5
physics_dt: !!binary aGVsbG8=
ego: !custom {shape: car}
