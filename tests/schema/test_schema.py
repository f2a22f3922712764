#!/usr/bin/python3
"""The JSON Schemas of docs/schema/ against the loaders, with Debian's python3-jsonschema.

  test_schema.py agreement --source DIR --shapetrack BIN --probe BIN
      Both ways, for scenarios (loader: `shapetrack validate`, sim/src/scenario_read.cc) and
      tracker config files (loader: sim::LoadTrackerConfigFile, through tests/schema/schema_probe):
      * keys: at every mapping of a set of base documents, the keys the schema allows are the
        keys the loader reads there. The scenario loader names them itself: an unknown key is
        refused with "(expected one of: ...)"; a key it lists that the schema lacks must be
        refused with any value. The tracker loader's keys are its option registry
        (`schema_probe fields`), compared field by field with the schema (type, range, choices);
      * types and ranges: every value of the base documents is mutated (wrong types, just
        inside / at / just outside each bound of the schema, huge and infinite numbers, the
        words a boolean may be written as, enum choices and a non-choice, ids, list lengths,
        each key removed, an unknown key added) and the mutated file goes through the loader
        and the schema: both must accept it or both refuse it;
      * every key of every schema object is present in some base document, so nothing in the
        schema goes unprobed.
      The one exception: a rule between values that a schema does not express (max_range >
      min_range, lo <= hi, unique ids, polygon geometry, speeds along segments, one frequency
      for all sensors) may refuse a file the schema accepts; such a refusal is let through only
      if every one of the loader's messages is one of those rules (CROSS_FIELD below).
  test_schema.py shipped --source DIR
      Both schemas are valid draft-07 schemas; every shipped scenario (scenarios/*.yaml,
      tests/sim/data/*.yaml) starts with the yaml-language-server line naming the schema and
      validates, and so do the examples of docs/scenarios.md and docs/tracker.md.
"""
import argparse
import copy
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import jsonschema
import yaml

DBL_MAX = sys.float_info.max
INT_MAX = 2**31 - 1
PROBE_KEY = "zz_probe"

# Loader messages of rules between values (no schema keyword says them). A refusal of a file
# the schema accepts passes only if all its messages are among these.
CROSS_FIELD = [
    "must exceed",                         # max_range > min_range, incidence_max > onset
    "must be larger than",                 # max_azimuth_deg > min_azimuth_deg
    "range [lo, hi] has lo > hi",
    "disappear must be later than appear",
    "speed becomes negative", "speed exceeds the limit",  # along segments
    "all sensors must share one scan frequency",
    # A sensor's keys against its model, which may come from sensor_defaults (or be the default
    # ldmrs): generic's keys and frequencies on an ldmrs sensor, ldmrs' keys on a generic one.
    "applies only with model", "must be 12.5, 25 or 50 Hz", "mutually exclusive",
    "elevations_deg must increase strictly",
    "waypoint coincides with the previous one", "speed is 0 at both ends", "the path doubles back",
    "duplicate object id",
    "box center farther than 50 m",        # the norm of [x, y]
    "polygon vertices", "polygon is self-intersecting", "polygon has zero area", "polygon is invalid",
    "polygon cannot be decomposed", "shape parts do not form one connected outline",
    "shape parts enclose a hole", "outline is degenerate",
]

# Values set together with a probed number so that a rule between values is not what the
# loader trips on: key -> (other key, value; None = remove it).
COMPANIONS = {
    "min_range": ("max_range", 2000), "max_range": ("min_range", 0.01),
    "incidence_onset_deg": ("incidence_max_deg", 90), "incidence_max_deg": ("incidence_onset_deg", 0),
    "min_azimuth_deg": ("max_azimuth_deg", 180), "max_azimuth_deg": ("min_azimuth_deg", -180),
    "appear": ("disappear", None), "disappear": ("appear", 0),
}

# Ways to write a boolean, for both loaders (yaml-cpp's and the option registry's parser differ).
BOOL_WORDS = [True, False, "true", "false", "yes", "no", "on", "off", "y", "n", "Y", "N", "Yes", "YES",
              "True", "TRUE", "On", "OFF", "tRUE", "yEs", "oN", " true ", "1", "0", 1, 0, 2, "maybe", ""]

SQUARE = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
SENSOR = {
    "x": 3.6, "y": 0.8, "yaw_deg": 15, "z": 0.5, "pitch_deg": 0, "frequency_hz": 25, "step_deg": 0.25,
    "mirrored": False,
    "layers": [{"elevation_deg": -1.2, "min_azimuth_deg": -60, "max_azimuth_deg": 50},
               {"elevation_deg": 0.4, "min_azimuth_deg": -35, "max_azimuth_deg": 50}],
    "min_range": 0.5, "max_range": 300, "range_resolution": 0.04, "range_sigma": 0.1,
    "azimuth_jitter_deg": 0.04, "dropout_rate": 0.01, "incidence_onset_deg": 60, "incidence_max_deg": 80,
    "ground": True, "ground_dropout_rate": 0.5, "clutter_rate": 0, "clutter_max_range": 50,
    "flexres": [{"start_deg": 50, "step_deg": 0.5}, {"start_deg": 10, "step_deg": 0.125}, {"start_deg": -10, "step_deg": 0.5}],
    "model": "ldmrs",
    "physics": {"divergence_v_deg": 0.8, "divergence_h_deg": 0.08, "subrays_v": 16, "subrays_h": 2, "range_10pct": 50,
                "detection_spread": 0.3, "echo_separation": 1, "pulse_width": 0.45, "max_echoes": 3,
                "ground_remission": 0.15, "interlaced": True},
}
GENERIC = {
    "x": 0, "y": 0, "yaw_deg": 0, "z": 1.8, "pitch_deg": 0, "frequency_hz": 10, "fov_deg": 360, "beams": 1800,
    "elevations_deg": [-15, -1, 1, 15], "min_range": 0.5, "max_range": 100, "range_resolution": 0.002,
    "range_sigma": 0.03, "azimuth_jitter_deg": 0, "dropout_rate": 0.01, "incidence_onset_deg": 60,
    "incidence_max_deg": 80, "ground": True, "ground_dropout_rate": 0.5, "clutter_rate": 0,
    "clutter_max_range": 50, "model": "generic",
}
GENERIC_SECTOR = {**{k: v for k, v in GENERIC.items() if k != "beams"}, "fov_deg": 90, "step_deg": 0.35}
SURFACES = [{"z": [0.5, 0.9], "side": "rear",
             "material": {"name": "plate", "remission": 0.8, "transmission": 0, "retro_gain": 20}}]
SEGMENTS = [{"duration": 1, "speed": 150, "acceleration": 0, "yaw_rate_deg": 3}]


def scenario_bases():
    """Valid scenarios that together hold every key of every branch of the schema."""
    a = {
        "name": "probe", "description": "schema probe", "duration": 5, "physics_dt": 0.001,
        "ego": {"shape": {"template": "car", "height": [0.3, 1.5], "material": "black_paint", "surfaces": SURFACES},
                "kind": "car",
                "motion": {"start": {"x": 0, "y": 0, "yaw_deg": 0, "speed": 10}, "segments": SEGMENTS}},
        "objects": [
            {"id": "o1", "shape": {"box": {"length": 4, "width": 2, "center": [0, 0]}, "height": [0.2, 1.0],
                                   "material": {"remission": 0.3}, "surfaces": SURFACES},
             "kind": "box", "appear": 1, "disappear": 9,
             "motion": {"waypoints": [{"x": 0, "y": -20, "speed": 5}, {"x": 10, "y": -20, "speed": 5},
                                      {"x": 20, "y": -15, "speed": 5}], "corner_radius": 2}},
            {"id": "o2", "shape": {"polygon": SQUARE, "height": [0.3, 1.5], "material": "glass", "surfaces": SURFACES}, "kind": "block", "appear": 0,
             "disappear": 10, "motion": {"start": {"x": 60, "y": -3, "yaw_deg": 10, "speed": 4}, "segments": SEGMENTS}},
            {"id": "o3", "shape": {"material": "wood", "surfaces": SURFACES,
                                   "parts": [{"polygon": SQUARE, "height": [0.3, 1.5], "material": "tyre", "surfaces": SURFACES},
                                             {"polygon": [[1, -0.5], [3, -0.5], [3, 0.5], [1, 0.5]], "height": [0.5, 0.9]}]},
             "kind": "towed", "appear": 0, "disappear": 10,
             "motion": {"start": {"x": 80, "y": 10, "yaw_deg": 180, "speed": 4}, "segments": SEGMENTS}},
            {"id": "o4", "shape": "van", "kind": "van", "appear": 0, "disappear": 10,
             "motion": {"start": {"x": 100, "y": -10, "yaw_deg": 0, "speed": 4}, "segments": SEGMENTS}},
        ],
        "statics": [{"id": "post", "shape": {"box": {"length": 0.5, "width": 0.5, "center": [0, 0]}, "height": [0, 1.2]},
                     "kind": "post", "appear": 0, "disappear": 10, "pose": {"x": 40, "y": 6, "yaw_deg": 0}}],
        "sensor_defaults": copy.deepcopy(SENSOR),
        "sensors": [{}],  # every key from sensor_defaults
        "ego_noise": {"speed_sigma": 0.05, "yaw_rate_sigma_deg": 0.1, "speed_bias": 0, "yaw_rate_bias_deg": 0},
        "perturbations": {"speed_scale": [0.9, 1.1], "ego_speed_scale": [0.95, 1.05], "longitudinal_offset": [-5, 5],
                          "lateral_offset": [-0.3, 0.3], "yaw_offset_deg": [-2, 2], "range_sigma": [0.05, 0.15]},
        "weather": {"rain_rate": 2, "fog_visibility": 500, "drop_remission": 0.02, "beam_aperture": 0.03},
        "lanes": [{"from": [-10, 0], "to": [200, 0], "width": 3.5}],
    }
    # A sensor's own keys (sensor_defaults' values would not be read where the sensor has its own).
    b = {"sensor_defaults": {}, "sensors": [copy.deepcopy(SENSOR)]}
    # The generic lidar: its own keys (360 deg by beams, a sector by step), and from sensor_defaults.
    c = {"sensor_defaults": {}, "sensors": [copy.deepcopy(GENERIC), copy.deepcopy(GENERIC_SECTOR)]}
    d = {"sensor_defaults": copy.deepcopy(GENERIC), "sensors": [{}]}
    return [("scenario-a", a), ("scenario-b", b), ("scenario-c", c), ("scenario-d", d)]


def config_base(registry):
    doc = {"preset": "default"}
    for f in registry["fields"]:
        *groups, name = f["key"].split(".")
        node = doc
        for g in groups:
            node = node.setdefault(g, {})
        if f["type"] == "bool":
            node[name] = f["boolean"]
        elif f["type"] == "enum":
            node[name] = f["value"]
        elif f["type"] == "int":
            node[name] = int(f["number"])
        else:
            node[name] = math.inf if f["number"] is None else f["number"]
    return doc


# ---------------------------------------------------------------- schema side

class Schema:
    def __init__(self, path):
        with open(path, encoding="utf-8") as fh:
            self.root = json.load(fh)
        jsonschema.Draft7Validator.check_schema(self.root)
        self.validator = jsonschema.Draft7Validator(self.root)
        self.resolver = jsonschema.RefResolver.from_schema(self.root)
        self.path = path

    def valid(self, instance):
        return self.validator.is_valid(instance)

    def _sub_valid(self, sub, instance):
        return jsonschema.Draft7Validator(sub, resolver=self.resolver).is_valid(instance)

    def _deref(self, s):
        while isinstance(s, dict) and "$ref" in s:  # draft-07: $ref's siblings do not apply
            s = self.resolver.resolve(s["$ref"])[1]
        return s

    def _applicable(self, s, instance):
        """The subschemas (s, its $ref target, the branches that accept `instance`) that apply."""
        s = self._deref(s)
        if not isinstance(s, dict):
            return []
        out = [s]
        for kw in ("oneOf", "anyOf"):
            for b in s.get(kw, []):
                if self._sub_valid(b, instance):
                    out += self._applicable(b, instance)
        for b in s.get("allOf", []):
            out += self._applicable(b, instance)
        if "if" in s:
            branch = s.get("then") if self._sub_valid(s["if"], instance) else s.get("else")
            if branch is not None:
                out += self._applicable(branch, instance)
        return out

    def at(self, doc, path):
        """The subschemas that apply to the value at `path` of `doc`."""
        schemas = self._applicable(self.root, doc)
        inst = doc
        for step in path:
            child = inst[step]
            nxt = []
            for s in schemas:
                if isinstance(step, str) and step in s.get("properties", {}):
                    nxt.append(s["properties"][step])
                elif isinstance(step, int) and "items" in s:
                    items = s["items"]
                    if isinstance(items, list):
                        if step < len(items):
                            nxt.append(items[step])
                    else:
                        nxt.append(items)
            schemas = [a for n in nxt for a in self._applicable(n, child)]
            inst = child
        return schemas

    def objects(self):
        """Every subschema with properties (the `if` conditions left out), with a JSON pointer."""
        out = []

        def walk(node, ptr):
            if isinstance(node, dict):
                if "properties" in node:
                    out.append((ptr, node))
                for k, v in node.items():
                    if k not in ("if", "properties", "enum", "const"):
                        walk(v, f"{ptr}/{k}")
                    elif k == "properties":
                        for pk, pv in v.items():
                            walk(pv, f"{ptr}/properties/{pk}")
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, f"{ptr}/{i}")
        walk(self.root, "#")
        return out


def bounds_of(schemas):
    """Every finite numeric bound the subschemas state (the +-DBL_MAX 'finite' markers left out)."""
    out = set()
    for s in schemas:
        for kw in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
            v = s.get(kw)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and abs(v) < DBL_MAX:
                out.add(v)
    return sorted(out)


def integer_of(schemas):
    return any(s.get("type") == "integer" for s in schemas)


def enum_of(schemas):
    out = []
    for s in schemas:
        out += s.get("enum", [])
    return out


# ---------------------------------------------------------------- documents

INF_MARK = "\u0000inf\u0000"


def dump(doc):
    """The document as YAML text for the loader: JSON (a subset of YAML), with YAML's .inf for
    infinities. The schema side validates the document itself, as a YAML 1.2 reader (an
    editor's language server) reads this text."""
    def mark(v):
        if isinstance(v, float) and math.isinf(v):
            return INF_MARK if v > 0 else "-" + INF_MARK
        if isinstance(v, dict):
            return {k: mark(x) for k, x in v.items()}
        if isinstance(v, list):
            return [mark(x) for x in v]
        return v
    text = json.dumps(mark(doc), ensure_ascii=False)
    return text.replace(json.dumps(INF_MARK), ".inf").replace(json.dumps("-" + INF_MARK), "-.inf") + "\n"


def get(doc, path):
    for step in path:
        doc = doc[step]
    return doc


def path_text(path):
    s = ""
    for step in path:
        s += f"[{step}]" if isinstance(step, int) else (f".{step}" if s else step)
    return s


def with_value(doc, path, value):
    d = copy.deepcopy(doc)
    if not path:
        return value
    parent = get(d, path[:-1])
    key = path[-1]
    parent[key] = value
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number and isinstance(key, int) and len(path) >= 2 and path[-2] in ("height", "z"):  # z: a surface band
        parent[1 - key] = 20 if key == 0 else 0
    elif number and isinstance(key, int) and len(path) >= 3 and path[-3] == "perturbations":
        parent[1 - key] = value
    elif number and isinstance(key, str) and key in COMPANIONS and isinstance(parent, dict):
        other, v = COMPANIONS[key]
        if v is None:
            parent.pop(other, None)
        else:
            parent[other] = v
    return d


def without(doc, path):
    d = copy.deepcopy(doc)
    parent = get(d, path[:-1])
    del parent[path[-1]]
    return d


def number_probes(schemas, base):
    integer = integer_of(schemas)
    vals = {0, base, 1e300, -1e300, math.inf, -math.inf}
    if integer:
        vals |= {INT_MAX, INT_MAX + 1, -INT_MAX - 1, -INT_MAX - 2, 1.5}
    for b in bounds_of(schemas):
        d = 1 if integer else 1e-6 * max(abs(b), 1.0)
        vals |= {b - d, b, b + d}
    for e in enum_of(schemas):
        vals |= {e, e + 1e-6}
    vals |= {12.5, 25, 50, 30} if enum_of(schemas) else set()
    if integer:
        vals = {int(v) if isinstance(v, float) and v.is_integer() and abs(v) < 1e18 else v for v in vals}
    return sorted(vals, key=lambda v: (str(type(v)), v)) + ["zz text", True, None, [1], {"a": 1}]


def string_probes(schemas, base):
    vals = [base, 7, True, None, [], {"a": 1}, "zz-not-a-choice"]
    vals += enum_of(schemas)
    if any("pattern" in s for s in schemas):  # ids
        vals += ["a", "a" * 64, "a" * 65, "", "has space", "x+y", "d.o-t_s", "ego", "ground", "clutter", -5]
    else:
        # Not for ids: the loader reads any scalar as text, so `id: 2.5` is the id "2.5", but
        # `id: 1.0e+5` has a '+'; the id schema takes strings and integers only.
        vals.append(2.5)
    return vals


class Probe:
    def __init__(self, label, path, doc, unknown=False, extra_key=None, is_base=False):
        self.label, self.path, self.doc = label, path, doc
        self.is_base = is_base          # must be accepted by both
        self.unknown = unknown          # the added key is PROBE_KEY: read the loader's key list
        self.extra_key = extra_key      # a key the loader lists but the schema lacks
        self.text = dump(doc)


def make_probes(label, schema, base, coverage, first_item_only=True):
    """Every mutation of `base` (see the module text); records which schema keys it covers."""
    probes = []

    def walk(value, path):
        schemas = schema.at(base, path)
        if isinstance(value, dict):
            props = set()
            for s in schemas:
                if "properties" in s:
                    props |= set(s["properties"])
                    coverage.setdefault(id(s), set()).update(value)
            for k in value:
                if k not in props:
                    raise SystemExit(f"FAIL {label}: key {path_text(path + [k])} of a base document (which the loader accepts) is not in the schema")
            p = Probe(label, path, with_value(base, path, {**value, PROBE_KEY: 1}), unknown=True)
            p.schema_keys = props
            probes.append(p)
            for k in value:
                probes.append(Probe(label, path + [k], without(base, path + [k])))
            for v in (5, "zz text", [], None):
                probes.append(Probe(label, path, with_value(base, path, v)))
            for k, v in value.items():
                walk(v, path + [k])
        elif isinstance(value, list):
            lengths = (0, 1, 2, 3, 16, 17)
            for n in lengths:
                if value and n != len(value):
                    probes.append(Probe(label, path, with_value(base, path, [value[i % len(value)] for i in range(n)])))
            for v in (5, "zz text", {"a": 1}, None):
                probes.append(Probe(label, path, with_value(base, path, v)))
            top_level_list = len(path) == 1
            for i, v in enumerate(value):
                if i == 0 or top_level_list or not first_item_only or not isinstance(v, (dict, list)):
                    walk(v, path + [i])
        elif isinstance(value, bool):
            for v in BOOL_WORDS + [None, [], {"a": 1}, 5.5]:
                probes.append(Probe(label, path, with_value(base, path, v)))
        elif isinstance(value, (int, float)):
            for v in number_probes(schemas, value):
                probes.append(Probe(label, path, with_value(base, path, v)))
        elif isinstance(value, str):
            for v in string_probes(schemas, value):
                probes.append(Probe(label, path, with_value(base, path, v)))
        else:
            raise SystemExit(f"{label}: unexpected base value {value!r}")

    for v in ([], 5, "zz text"):
        probes.append(Probe(label, [], v))
    walk(base, [])
    return probes


# ---------------------------------------------------------------- loader side

DIAG = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<key>.*?): (?P<msg>.*)$")


def run_scenario_loader(shapetrack, files):
    out = subprocess.run([shapetrack, "validate", *files], capture_output=True, text=True)
    if out.returncode not in (0, 2):
        raise SystemExit(f"shapetrack validate exited {out.returncode}: {out.stderr[-2000:]}")
    results = {f: {"ok": False, "errors": []} for f in files}
    for line in out.stdout.splitlines():
        if line.endswith(" (warning)"):
            continue
        if line.endswith(": ok") and line[:-4] in results:
            results[line[:-4]]["ok"] = True
            continue
        m = DIAG.match(line)
        if not m or m["file"] not in results:
            raise SystemExit(f"unexpected line from shapetrack validate: {line}")
        key = "" if m["key"] == "(top level)" else m["key"]
        results[m["file"]]["errors"].append({"key": key, "message": m["msg"]})
    return results


def run_config_loader(probe, files):
    out = subprocess.run([probe, "config", *files], capture_output=True, text=True, check=True)
    results = {}
    for line in out.stdout.splitlines():
        r = json.loads(line)
        results[r["file"]] = r
    return results


# ---------------------------------------------------------------- comparison

def related(error_key, path):
    parent = path_text(path[:-1]) if path else ""
    return error_key.startswith(parent) or path_text(path).startswith(error_key) and error_key != ""


def compare(schema, probes, results, failures, stats, check_key_lists):
    for p, f in probes:
        r = results[f]
        loader_ok = r["ok"]
        schema_ok = schema.valid(p.doc)
        where = f"{p.label}: {path_text(p.path) or '(root)'}"
        shown = f"(value {value_at(p)!r})"
        if p.is_base:
            if not (loader_ok and schema_ok):
                failures.append(f"{p.label}: the base document is refused: loader {r['errors'][:5]}, "
                                f"schema {'accepts' if schema_ok else 'refuses'}")
            continue
        if p.unknown:
            key = path_text(p.path + [PROBE_KEY])
            hits = [e for e in r["errors"] if e["key"] == key and e["message"].startswith(f"unknown key '{PROBE_KEY}'")]
            if schema_ok or loader_ok or not hits:
                failures.append(f"{where}: an unknown key: schema {'accepts' if schema_ok else 'refuses'}, "
                                f"loader {'accepts' if loader_ok else 'refuses'} ({r['errors'][:3]})")
                continue
            if check_key_lists:
                m = re.search(r"\(expected one of: (.*)\)$", hits[0]["message"])
                loader_keys = set(m[1].split(", ")) if m else set()
                missing = p.schema_keys - loader_keys
                if missing:
                    failures.append(f"{where}: the schema allows {sorted(missing)}, the loader does not read them here "
                                    f"(it reads {sorted(loader_keys)})")
                p.loader_extra = loader_keys - p.schema_keys
            stats["agree"] += 1
            continue
        if p.extra_key is not None:
            if loader_ok or schema_ok:
                failures.append(f"{where}: key '{p.extra_key}': loader {'accepts' if loader_ok else 'refuses'}, "
                                f"schema {'accepts' if schema_ok else 'refuses'} it here:\n{shown}")
            else:
                stats["agree"] += 1
            continue
        if loader_ok == schema_ok:
            if not loader_ok and not any(related(e["key"], p.path) for e in r["errors"]):
                failures.append(f"{where}: both refuse, but the loader for unrelated reasons {r['errors'][:3]}:\n{shown}")
            else:
                stats["agree"] += 1
        elif schema_ok and r["errors"] and all(any(c in e["message"] for c in CROSS_FIELD) for e in r["errors"]):
            stats["cross-field"] += 1
            stats["cross-field list"].append(f"{where} = {repr(value_at(p))[:100]}: {r['errors'][0]['message']}")
        else:
            failures.append(f"{where}: loader {'accepts' if loader_ok else 'refuses'}, schema "
                            f"{'accepts' if schema_ok else 'refuses'} {value_at(p)!r} ({r['errors'][:3]})")


def value_at(p):
    try:
        return get(p.doc, p.path)
    except (KeyError, IndexError, TypeError):
        return "(removed)"


def run_probes(tmp, name, probes, loader):
    files = []
    for i, p in enumerate(probes):
        f = os.path.join(tmp, f"{name}-{i:05d}.yaml")
        with open(f, "w", encoding="utf-8") as fh:
            fh.write(p.text)
        files.append(f)
    return list(zip(probes, files)), loader(files)


def check_coverage(schema, coverage, failures):
    for ptr, s in schema.objects():
        if s.get("additionalProperties") is not False:
            failures.append(f"{schema.path} {ptr}: an object without additionalProperties: false")
        missing = set(s["properties"]) - coverage.get(id(s), set())
        if missing:
            failures.append(f"{schema.path} {ptr}: no base document holds {sorted(missing)}: they go unprobed")


def check_registry(schema, registry, failures):
    """Field by field: the schema's leaf for each registry key, and no leaf the registry lacks."""
    leaves = {}

    def walk(s, prefix):
        for k, v in s.get("properties", {}).items():
            key = f"{prefix}{k}"
            if "properties" in v:
                walk(v, key + ".")
            elif key != "preset":
                leaves[key] = v
    walk(schema.root, "")
    fields = {f["key"]: f for f in registry["fields"]}
    for key in sorted(set(leaves) - set(fields)):
        failures.append(f"tracker config schema: '{key}' is no option of the registry")
    for key in sorted(set(fields) - set(leaves)):
        failures.append(f"tracker config schema: option '{key}' is missing")
    for key in sorted(set(fields) & set(leaves)):
        f, s = fields[key], leaves[key]
        if f["type"] == "enum":
            if s.get("enum") != f["choices"]:
                failures.append(f"tracker config schema: {key}: enum {s.get('enum')} != choices {f['choices']}")
            continue
        if f["type"] == "bool":
            if {"type": "boolean"} not in s.get("anyOf", []):
                failures.append(f"tracker config schema: {key}: not a boolean")
            continue
        num = next((b for b in s.get("anyOf", []) if "type" in b), s)
        want_type = "integer" if f["type"] == "int" else "number"
        if num.get("type") != want_type:
            failures.append(f"tracker config schema: {key}: type {num.get('type')} != {want_type}")
        for end, closed, open_ in (("lo", "minimum", "exclusiveMinimum"), ("hi", "maximum", "exclusiveMaximum")):
            if f[end] is None:
                continue
            kw = open_ if f[end + "_open"] else closed
            if num.get(kw) != f[end]:
                failures.append(f"tracker config schema: {key}: {kw} {num.get(kw)} != the registry's {f[end]}")
        if f["inf_ok"] != any(b.get("const") == "inf" for b in s.get("anyOf", [])):
            failures.append(f"tracker config schema: {key}: inf allowed by one side only")
    s = schema.root["properties"].get("preset", {})
    if s.get("enum") != registry["presets"]:
        failures.append(f"tracker config schema: preset enum {s.get('enum')} != {registry['presets']}")


def agreement(args):
    failures = []
    stats = {"agree": 0, "cross-field": 0, "cross-field list": []}
    scenario = Schema(os.path.join(args.source, "docs/schema/scenario.schema.json"))
    config = Schema(os.path.join(args.source, "docs/schema/tracker-config.schema.json"))
    registry = json.loads(subprocess.run([args.probe, "fields"], capture_output=True, text=True, check=True).stdout)
    # Some thousand small files: in memory where there is a tmpfs.
    with tempfile.TemporaryDirectory(dir="/dev/shm" if os.access("/dev/shm", os.W_OK) else None) as tmp:
        # Scenarios.
        coverage, probes = {}, []
        for label, base in scenario_bases():
            if not scenario.valid(base):
                failures.append(f"{label}: the schema refuses the base document")
            probes += make_probes(label, scenario, base, coverage)
            probes.append(Probe(label, [], base, is_base=True))
        pairs, results = run_probes(tmp, "scenario", probes, lambda f: run_scenario_loader(args.shapetrack, f))
        compare(scenario, pairs, results, failures, stats, check_key_lists=True)
        # Keys the loader lists at a mapping but the schema lacks: refused with any value.
        extra = []
        for p in probes:
            for k in sorted(getattr(p, "loader_extra", set())):
                for v in (1, 0, "x", True, [0, 0], {}, [[0, 0], [1, 0], [0, 1]]):
                    doc = with_value(p.doc, p.path, {**{a: b for a, b in get(p.doc, p.path).items() if a != PROBE_KEY}, k: v})
                    q = Probe(p.label, p.path + [k], doc, extra_key=k)
                    extra.append(q)
        if extra:
            pairs2, results2 = run_probes(tmp, "scenario-extra", extra, lambda f: run_scenario_loader(args.shapetrack, f))
            compare(scenario, pairs2, results2, failures, stats, check_key_lists=False)
        check_coverage(scenario, coverage, failures)
        n_scenario = len(probes) + len(extra)

        # Tracker config files.
        check_registry(config, registry, failures)
        base = config_base(registry)
        if not config.valid(base):
            failures.append("tracker config: the schema refuses the base document (every option at its default)")
        coverage = {}
        probes = make_probes("tracker-config", config, base, coverage, first_item_only=False)
        probes.append(Probe("tracker-config", [], base, is_base=True))
        pairs, results = run_probes(tmp, "config", probes, lambda f: run_config_loader(args.probe, f))
        compare(config, pairs, results, failures, stats, check_key_lists=False)
        check_coverage(config, coverage, failures)
        n_config = len(probes)

    print(f"{n_scenario} scenario and {n_config} tracker config mutations: {stats['agree']} agree, "
          f"{stats['cross-field']} refused by the loader for a rule between values only")
    if args.verbose:
        for line in stats["cross-field list"]:
            print("  rule between values:", line)
    for f in failures[:60]:
        print("FAIL", f)
    if failures:
        print(f"{len(failures)} disagreements between the schemas and the loaders")
        return 1
    return 0


# ---------------------------------------------------------------- shipped files

HEADER = re.compile(r"^# yaml-language-server: \$schema=(\S+)$")


def yaml_block_after(path, marker):
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    at = text.index(marker)
    m = re.compile(r"```yaml\n(.*?)```", re.S).search(text, at)
    return yaml.load(m[1], Loader=yaml.CSafeLoader)


def shipped(args):
    failures = []
    src = args.source
    scenario = Schema(os.path.join(src, "docs/schema/scenario.schema.json"))
    config = Schema(os.path.join(src, "docs/schema/tracker-config.schema.json"))
    files = []
    for d in ("scenarios", "tests/sim/data"):
        files += sorted(os.path.join(src, d, f) for f in os.listdir(os.path.join(src, d)) if f.endswith(".yaml"))
    for f in files:
        with open(f, encoding="utf-8") as fh:
            text = fh.read()
        m = HEADER.match(text.split("\n", 1)[0])
        if not m:
            failures.append(f"{f}: the first line is not '# yaml-language-server: $schema=...'")
        elif os.path.realpath(os.path.join(os.path.dirname(f), m[1])) != os.path.realpath(scenario.path):
            failures.append(f"{f}: $schema={m[1]} is not docs/schema/scenario.schema.json")
        for e in scenario.validator.iter_errors(yaml.load(text, Loader=yaml.CSafeLoader)):
            failures.append(f"{f}: {'.'.join(map(str, e.absolute_path)) or '(root)'}: {e.message[:300]}")
    # The shipped sweep files (mc --sweep-file) against their schema, with the same header rule.
    sweep = Schema(os.path.join(src, "docs/schema/sweep.schema.json"))
    sweep_dir = os.path.join(src, "scenarios", "sweeps")
    sweeps = sorted(os.path.join(sweep_dir, f) for f in os.listdir(sweep_dir) if f.endswith(".yaml"))
    for f in sweeps:
        with open(f, encoding="utf-8") as fh:
            text = fh.read()
        m = HEADER.match(text.split("\n", 1)[0])
        if not m or os.path.realpath(os.path.join(os.path.dirname(f), m[1])) != os.path.realpath(sweep.path):
            failures.append(f"{f}: the first line is not '# yaml-language-server: $schema=../../docs/schema/sweep.schema.json'")
        for e in sweep.validator.iter_errors(yaml.load(text, Loader=yaml.CSafeLoader)):
            failures.append(f"{f}: {'.'.join(map(str, e.absolute_path)) or '(root)'}: {e.message[:300]}")
    if not sweeps:
        failures.append(f"{sweep_dir}: no sweep file")
    examples = [(scenario, "docs/scenarios.md", "## Commented example"), (config, "docs/tracker.md", "**Config file**")]
    for schema, doc, marker in examples:
        for e in schema.validator.iter_errors(yaml_block_after(os.path.join(src, doc), marker)):
            failures.append(f"{doc} ({marker}): {'.'.join(map(str, e.absolute_path)) or '(root)'}: {e.message[:300]}")
    print(f"{len(files)} shipped scenarios, {len(sweeps)} sweep files and {len(examples)} documentation examples checked")
    for f in failures:
        print("FAIL", f)
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["agreement", "shipped"])
    ap.add_argument("--source", required=True)
    ap.add_argument("--shapetrack")
    ap.add_argument("--probe")
    ap.add_argument("--verbose", action="store_true", help="list the refusals let through as rules between values")
    args = ap.parse_args()
    return agreement(args) if args.mode == "agreement" else shipped(args)


if __name__ == "__main__":
    sys.exit(main())
