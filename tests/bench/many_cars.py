#!/usr/bin/env python3
# usage: many_cars.py N DURATION > cars.yaml — the scenario of bench_sim.cc's ManyCarsYaml(N,
# DURATION) (keep the two the same): N cars on a grid of lanes around the ego, for timing
# `shapetrack simulate` with many objects (docs/performance.md, Simulator, "Many objects").
import math, sys
n=int(sys.argv[1]); dur=float(sys.argv[2])
lanes=max(2, round(math.sqrt(n/4.0)))
per=(n+lanes-1)//lanes
print(f"name: cars-{n}\nduration: {dur}\nego:\n  motion:\n    start: {{x: 0, y: 0, yaw_deg: 0, speed: 10}}\nobjects:")
for i in range(n):
    lane=i%lanes; k=i//lanes
    ly=3.5*(lane-lanes//2+(1 if lane>=lanes//2 else 0))
    fwd= lane%2==0
    x=-6.0*per+12.0*k+3.0*(lane%4)
    print(f"  - {{id: c{i}, shape: car, motion: {{start: {{x: {x:g}, y: {ly:g}, yaw_deg: {0 if fwd else 180}, speed: {8+i%7}}}}}}}")
