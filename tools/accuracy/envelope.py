#!/usr/bin/env python3
"""The envelope tables of docs/accuracy.md ("Across the envelope") from a sweep folder.

    build/bin/shapetrack mc --sweep-file scenarios/sweeps/paper-1-family.yaml --out runs/p1fam
    tools/accuracy/envelope.py runs/p1fam --family paper-1 > table.md

Reads OUT/sweep.json and OUT/sweep.csv (docs/outputs.md, "shapetrack mc --sweep") and prints, per
point, the grid tracker's figures against issue 27's targets, with a mark per target:

- anchor drift std <= 0.15 m in turns at 0.05 m cells (paper-1 family), <= 0.2 m otherwise;
- |mean lateral velocity error| <= 0.1 m/s;
- the largest speed error while leaving the FOV <= 0.5 m/s, the kf's at least 4x larger;
- paper-1 family: last hull IoU >= 0.85 and mean hull IoU >= 0.7;
- speed RMSE and leaving speed error no worse than the box tracker's: the paired grid - box
  difference over the point's runs, marked x only where its 95 % CI lies above 0.

Then the number of points that meet each target. Means are over the point's runs (one value per
run); `n` below a point's run count means runs without that metric (e.g. no FOV exit).
"""
import argparse
import csv
import json
import os
import sys


def read(out):
    with open(os.path.join(out, "sweep.json")) as f:
        sweep = json.load(f)
    cells = {}
    with open(os.path.join(out, "sweep.csv"), newline="") as f:
        for row in csv.DictReader(f):
            def num(k):
                return float(row[k]) if row[k] not in ("", "nan") else float("nan")
            cells[(int(row["point"]), row["tracker"], row["object"], row["metric"])] = (
                num("mean"), num("ci95_low"), num("ci95_high"), int(row["n"]))
    return sweep, cells


def fmt(v, d=2):
    return "–" if v != v else f"{v:.{d}f}"


def pipeline_table(sweep, cells, heads, short, obj):
    """Per point: scene GOSPA (mean) per tracker, the paired grid - box difference with its CI,
    ID switches of the object (mean per run), missed objects and false tracks per sweep."""
    trackers = [t for t in sweep["trackers"] if "-" not in t]
    cols = [short[k] for k in heads] + ["GOSPA " + " / ".join(trackers), "GOSPA g−b [CI]",
                                        "ID switches " + " / ".join(trackers), "missed / false (grid)"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    nan = (float("nan"),) * 3 + (0,)
    better = worse = 0
    for p in sweep["points"]:
        i = p["index"]
        g = [cells.get((i, t, "_scene", "gospa_mean"), nan)[0] for t in trackers]
        d = cells.get((i, "grid-box", "_scene", "gospa_mean"), nan)
        better += d[2] < 0
        worse += d[1] > 0
        ids = [cells.get((i, t, obj, "id_switches"), nan)[0] for t in trackers]
        miss = cells.get((i, "grid", "_scene", "missed_objects_mean"), nan)[0]
        false = cells.get((i, "grid", "_scene", "false_tracks_mean"), nan)[0]
        print("| " + " | ".join([p["values"][k] for k in heads] + [" / ".join(fmt(x) for x in g),
              f"{fmt(d[0])} [{fmt(d[1])}, {fmt(d[2])}]", " / ".join(fmt(x) for x in ids), f"{fmt(miss)} / {fmt(false)}"]) + " |")
    print()
    print(f"- grid GOSPA below the box tracker's (paired CI below 0) at {better} of {len(sweep['points'])} points, "
          f"above it (CI above 0) at {worse}")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep")
    ap.add_argument("--family", choices=["paper-1", "paper-2", "generic"], required=True)
    ap.add_argument("--pipeline", action="store_true",
                    help="a sweep run with --association pipeline: GOSPA, ID switches, missed and false tracks per point")
    ap.add_argument("--object", default=None, help="the scored object (default: the only one)")
    args = ap.parse_args()
    sweep, cells = read(args.sweep)
    objects = sorted({k[2] for k in cells if k[2] != "_scene"})
    obj = args.object or objects[0]
    keys = [p["key"] for p in sweep["parameters"]]
    heads = []  # the first key of each group: the columns that name a point
    seen = set()
    for n, p in enumerate(sweep["parameters"]):
        g = p.get("group", n)
        if g not in seen:
            seen.add(g)
            heads.append(p["key"])
    short = {k: k.split(".")[-1].replace("_deg", "").replace("frequency_hz", "Hz") for k in heads}
    for k in heads:
        if k.startswith("ego."):
            short[k] = "ego " + short[k]
    if args.pipeline:
        return pipeline_table(sweep, cells, heads, short, obj)
    turn = args.family == "paper-1"
    drift_limit = 0.15 if turn else 0.2

    def get(point, tracker, metric):
        return cells.get((point, tracker, obj, metric), (float("nan"),) * 3 + (0,))

    cols = ([short[k] for k in heads] + ["drift", "lat", "exit grid / kf"] + (["hull last / mean"] if turn else []) +
            ["speed g−b [CI]", "exit g−b [CI]"])
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    passed = {}
    total = 0

    def mark(name, ok):
        if ok is None:
            return ""
        passed.setdefault(name, [0, 0])
        passed[name][1] += 1
        passed[name][0] += bool(ok)
        return " ✓" if ok else " ✗"

    for p in sweep["points"]:
        i = p["index"]
        total += 1
        vals = [p["values"][k] for k in heads]
        drift = get(i, "grid", "anchor_drift_std")[0]
        lat = get(i, "grid", "lateral_velocity_mean")[0]
        eg, ek = get(i, "grid", "leaving_speed_error_max")[0], get(i, "kf", "leaving_speed_error_max")[0]
        sp = get(i, "grid-box", "speed_rmse")
        ex = get(i, "grid-box", "leaving_speed_error_max")
        row = vals + [fmt(drift) + mark("drift", drift <= drift_limit if drift == drift else None),
                      fmt(lat) + mark("lat", abs(lat) <= 0.1 if lat == lat else None),
                      fmt(eg) + " / " + fmt(ek) + mark("exit", (eg <= 0.5 and ek >= 4 * eg) if eg == eg and ek == ek else None)]
        if turn:
            hl, hm = get(i, "grid", "hull_iou")[0], get(i, "grid", "hull_iou_mean")[0]
            row.append(fmt(hl) + " / " + fmt(hm) + mark("hull", (hl >= 0.85 and hm >= 0.7) if hl == hl and hm == hm else None))
        row.append(f"{fmt(sp[0])} [{fmt(sp[1])}, {fmt(sp[2])}]" + mark("speed vs box", not (sp[1] > 0) if sp[1] == sp[1] else None))
        row.append(f"{fmt(ex[0])} [{fmt(ex[1])}, {fmt(ex[2])}]" + mark("exit vs box", not (ex[1] > 0) if ex[1] == ex[1] else None))
        print("| " + " | ".join(row) + " |")
    print()
    names = {"drift": f"anchor drift std ≤ {drift_limit} m", "lat": "|mean lateral velocity| ≤ 0.1 m/s",
             "exit": "leaving speed error ≤ 0.5 m/s and kf ≥ 4×", "hull": "last hull IoU ≥ 0.85 and mean ≥ 0.7",
             "speed vs box": "speed RMSE no worse than box (paired)", "exit vs box": "leaving speed error no worse than box (paired)"}
    for k, (ok, n) in passed.items():
        print(f"- {names[k]}: {ok} of {n} points" + (f" ({total - n} without the metric)" if n < total else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
