#!/usr/bin/env python3
"""Paper-2 (the oncoming car of the paper's Fig. 7-8) tracked scan by scan from Python: the grid
tracker against the mean-point Kalman filter, speed over time against the truth.

Run it from a build (PYTHONPATH is the folder of the built module):

    PYTHONPATH=build/python /usr/bin/python3 examples/track_paper2.py [OUT.png]

Cells are marked with `# %%` (VS Code, Jupyter's jupytext, Spyder run them one by one).
"""
# %% Set-up: the module, matplotlib without a display.
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shapetrack  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
out_png = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path("track_paper2.png")

# %% The scenario and the simulator. `shapetrack run --seed 1` simulates with derive_seed(1, "sim").
scenario = shapetrack.load_scenario(ROOT / "scenarios" / "paper-2.yaml")
sim = shapetrack.Simulation(scenario, seed=shapetrack.derive_seed(1, "sim"))
target = "oncoming"
print(f"{scenario.name}: {scenario.description}")
print("objects:", [o["id"] for o in sim.objects], "- sensors:", len(sim.sensors))

# %% Two trackers with their options as dicts (the keys of `shapetrack options`).
trackers = {
    "grid": shapetrack.Tracker("grid", {"grid": {"num_particles": 100}}, seed=1, sensors=sim.sensors),
    "kf": shapetrack.Tracker("kf", sensors=sim.sensors),
}

# %% Scan by scan: the target's points (oracle association: the simulator's labels), the ego motion,
# predict and update, keep the estimates. Nothing is fed before the car is first seen; the track
# is dropped after 10 scans without points, as `shapetrack run` does (--max-misses 10).
series = {name: {"t": [], "speed": []} for name in trackers}
truth_t, truth_speed = [], []
last_time = None
misses = 0
for frame in sim:
    points = frame["points"]
    mine = np.sort(points[points["label"] == target], order="time", kind="stable")
    if last_time is None and len(mine) == 0:
        continue
    misses = 0 if len(mine) else misses + 1
    if misses >= 10:
        print(f"t = {frame['end_time']:.2f} s: no points for 10 scans, track dropped")
        break
    t = float(mine["time"].mean()) if len(mine) else 0.5 * (frame["start_time"] + frame["end_time"])
    ego = dict(frame["ego"], start_time=last_time if last_time is not None else t, end_time=t)
    for name, tracker in trackers.items():
        tracker.predict(t, ego)
        tracker.update(mine)
        estimate = tracker.estimate()
        if estimate["initialized"]:
            series[name]["t"].append(estimate["time"])
            series[name]["speed"].append(estimate["speed"])
    truth = sim.truth_at(target, t)
    truth_t.append(t)
    truth_speed.append(float(np.linalg.norm(truth["velocity"])))
    last_time = t

final = trackers["grid"].estimate()
print(f"grid: {len(series['grid']['t'])} estimates, last hull {len(final['hull'])} vertices, "
      f"map {final['grid']['probability'].shape if final['grid'] else None}")

# %% Speed over ground: grid against kf, and the truth.
fig, ax = plt.subplots(figsize=(8, 4.5))
ax.plot(truth_t, truth_speed, color="black", linewidth=1.0, label="truth")
ax.plot(series["grid"]["t"], series["grid"]["speed"], label="grid (RBPF)")
ax.plot(series["kf"]["t"], series["kf"]["speed"], label="kf (mean point)")
ax.set_xlabel("time [s]")
ax.set_ylabel("speed over ground [m/s]")
ax.set_title("paper-2: oncoming car")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
out_png.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out_png, dpi=100)
print(f"wrote {out_png}")
