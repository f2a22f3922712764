duration: five
physics_dt: "0.001"
