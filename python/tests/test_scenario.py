# Loading and validating scenarios: the same diagnostics as `shapetrack validate`.
import re

import pytest

import shapetrack

LOCATED = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): (?P<key>[^:]+): .+$")

# Three problems: a negative duration, an unknown key, a segment without duration.
BAD = """\
name: bad
duration: -3
ego:
  shape: car
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 10}
objects:
  - id: car1
    shape: car
    colour: red
    motion:
      start: {x: 20, y: 0, yaw_deg: 0, speed: 5}
      segments:
        - {yaw_rate_deg: 5}
"""


def test_every_shipped_scenario_loads(scenarios):
    files = sorted(scenarios.glob("*.yaml"))
    assert len(files) >= 10
    for f in files:
        s = shapetrack.load_scenario(f)
        assert s.name == f.stem
        assert s.duration > 0
        assert s.source == str(f)
        assert shapetrack.validate(str(f)) == s.warnings


def test_scenario_properties(scenarios):
    s = shapetrack.load_scenario(scenarios / "paper-2.yaml")
    assert s.name == "paper-2"
    assert s.duration == 20
    assert s.object_ids == ["oncoming", "occluder"]
    again = shapetrack.load_scenario_string(s.resolved_yaml(), "resolved")
    assert again.resolved_yaml() == s.resolved_yaml()


def test_bad_scenario_raises_the_cli_diagnostics(tmp_path, cli):
    path = tmp_path / "bad.yaml"
    path.write_text(BAD)
    with pytest.raises(shapetrack.ScenarioError) as info:
        shapetrack.load_scenario(path)
    error = info.value
    assert isinstance(error, ValueError) and isinstance(error, shapetrack.Error)
    lines = str(error).splitlines()
    assert len(lines) >= 3
    for line in lines:
        m = LOCATED.match(line)
        assert m, line
        assert m["file"] == str(path)
    # Exactly what the command line prints, in the same order.
    result = cli("validate", path, check=False)
    assert result.returncode == 2
    assert result.stdout.splitlines() == lines
    # The same, structured.
    assert [d["text"] for d in error.diagnostics] == lines
    duration = next(d for d in error.diagnostics if d["key_path"] == "duration")
    assert (duration["line"], duration["column"]) == (2, 11)
    assert any(d["key_path"] == "objects[0].colour" for d in error.diagnostics)
    with pytest.raises(shapetrack.ScenarioError):
        shapetrack.validate(path)


def test_bad_scenario_string_names_its_source():
    with pytest.raises(shapetrack.ScenarioError) as info:
        shapetrack.load_scenario_string(BAD, "inline.yaml")
    assert str(info.value).startswith("inline.yaml:")


def test_yaml_syntax_error_is_located():
    with pytest.raises(shapetrack.ScenarioError) as info:
        shapetrack.load_scenario_string("name: x\nduration: [1,\n", "broken.yaml")
    assert LOCATED.match(str(info.value).splitlines()[0]) or re.match(r"^broken\.yaml:\d+:\d+: ", str(info.value))


def test_missing_file_raises(tmp_path):
    with pytest.raises(shapetrack.ScenarioError) as info:
        shapetrack.load_scenario(tmp_path / "none.yaml")
    assert "none.yaml" in str(info.value)
