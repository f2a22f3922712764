# run() and mc(): the folders of `shapetrack run` and `shapetrack mc`, byte for byte.
import json

import pytest

import shapetrack


def test_run_gives_the_cli_tracks_byte_for_byte(scenarios, tmp_path, cli):
    scenario = scenarios / "paper-1.yaml"
    cli("run", scenario, "--out", tmp_path / "cli", "--seed", 11, "--trackers", "grid,kf,box",
        "--set", "grid.num_particles=60")
    out = shapetrack.run(scenario, tmp_path / "py", seed=11, trackers=["grid", "kf", "box"],
                         options={"grid": {"num_particles": 60}})
    assert out == str(tmp_path / "py")
    for name in ("tracks.csv", "shapes.csv", "scans.csv", "truth.csv", "warnings.csv", "grids.jsonl"):
        mine = (tmp_path / "py" / name).read_bytes()
        assert len(mine) > 0, name
        assert mine == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "report.html").stat().st_size > 0
    run = json.loads((tmp_path / "py" / "run.json").read_text())
    assert run["seed"] == 11
    # A different seed is a different run (the comparison above can fail).
    shapetrack.run(scenario, tmp_path / "other", seed=12, trackers="grid,kf,box",
                   options={"grid.num_particles": 60}, report=False, write_grids=False)
    assert (tmp_path / "other" / "tracks.csv").read_bytes() != (tmp_path / "cli" / "tracks.csv").read_bytes()
    assert not (tmp_path / "other" / "report.html").exists()
    assert not (tmp_path / "other" / "grids.jsonl").exists()


def test_run_refuses_bad_input_before_writing(scenarios, tmp_path):
    out = tmp_path / "never"
    with pytest.raises(shapetrack.OptionsError, match="grid.alpha"):
        shapetrack.run(scenarios / "paper-1.yaml", out, options={"grid": {"alpha": -1}})
    with pytest.raises(shapetrack.OptionsError, match="trackers: unknown tracker 'gird'"):
        shapetrack.run(scenarios / "paper-1.yaml", out, trackers=["gird"])
    with pytest.raises(shapetrack.OptionsError, match="max_misses"):
        shapetrack.run(scenarios / "paper-1.yaml", out, max_misses=0)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nduration: 0\n")
    with pytest.raises(shapetrack.ScenarioError, match=r"bad\.yaml:2:11: duration: "):
        shapetrack.run(bad, out)
    assert not out.exists()


def test_mc_gives_the_cli_batch_byte_for_byte(scenarios, tmp_path, cli):
    scenario = scenarios / "crash.yaml"
    args = ("--runs", 3, "--seed", 5, "--trackers", "kf,box", "--jobs", 2)
    cli("mc", scenario, "--out", tmp_path / "cli", *args, "--quiet")
    out = shapetrack.mc(scenario, tmp_path / "py", runs=3, seed=5, trackers=["kf", "box"], jobs=2)
    assert out == str(tmp_path / "py")
    for name in ("runs.csv", "summary.json", "mc.json"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "report.html").exists()
    # Shards through Python merge like shards of the command line.
    for i in range(2):
        shapetrack.mc(scenario, tmp_path / f"shard{i}", runs=3, seed=5, trackers="kf,box", shard=(i, 2))
        assert not (tmp_path / f"shard{i}" / "report.html").exists()
    cli("mc-merge", tmp_path / "shard0", tmp_path / "shard1", "--out", tmp_path / "merged")
    assert (tmp_path / "merged" / "runs.csv").read_bytes() == (tmp_path / "cli" / "runs.csv").read_bytes()
    with pytest.raises(shapetrack.OptionsError, match="shard"):
        shapetrack.mc(scenario, tmp_path / "x", runs=3, shard=(2, 2))
    # Another batch in the same folder is refused, as by the command line.
    with pytest.raises(shapetrack.InputError):
        shapetrack.mc(scenario, tmp_path / "py", runs=3, seed=6, trackers=["kf", "box"])


def test_instances_take_their_prefixed_options(scenarios, tmp_path):
    out = tmp_path / "inst"
    shapetrack.run(scenarios / "paper-1.yaml", out, seed=2, trackers=["kf", "kf@noisy"],
                   options={"noisy:kalman.measurement_sigma": 2.0}, report=False, write_grids=False)
    run = json.loads((out / "run.json").read_text())
    assert run["tracker_options"]["instances"]["kf@noisy"]["kalman"]["measurement_sigma"] == 2.0
    assert run["tracker_options"]["kalman"]["measurement_sigma"] != 2.0
    with pytest.raises(shapetrack.OptionsError, match="no tracker instance 'fine'"):
        shapetrack.run(scenarios / "paper-1.yaml", tmp_path / "bad", trackers=["kf"],
                       options={"fine:kalman.accel_sigma": 1.0})
    assert not (tmp_path / "bad").exists()


def test_mc_sweep_gives_the_cli_sweep_byte_for_byte(scenarios, tmp_path, cli):
    scenario = scenarios / "crash.yaml"
    key = "ego.motion.start.speed"
    cli("mc", scenario, "--out", tmp_path / "cli", "--runs", 2, "--seed", 5, "--trackers", "kf",
        "--sweep", f"{key}=8,12.5", "--quiet")
    out = shapetrack.mc(scenario, tmp_path / "py", runs=2, seed=5, trackers=["kf"], sweep={key: [8, 12.5]})
    assert out == str(tmp_path / "py")
    for name in ("sweep.json", "sweep.csv", "points/p001/runs.csv", "points/p001/scenario.yaml"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "report.html").exists()
    assert json.loads((tmp_path / "py" / "sweep.json").read_text())["points"][1]["values"] == {key: "12.5"}
    # The other spellings of a sweep, and zip.
    shapetrack.mc(scenario, tmp_path / "zip", runs=1, trackers="kf", report=False, zip=True,
                  sweep=[(key, [8, 9]), "duration=3,4"])
    assert not (tmp_path / "zip" / "report.html").exists()
    assert len(json.loads((tmp_path / "zip" / "sweep.json").read_text())["points"]) == 2
    with pytest.raises(shapetrack.OptionsError, match="a value must be a number"):
        shapetrack.mc(scenario, tmp_path / "x", sweep={key: [None]})
    with pytest.raises(shapetrack.OptionsError, match="expected a list of values"):
        shapetrack.mc(scenario, tmp_path / "x", sweep={key: 3})
    with pytest.raises(shapetrack.InputError, match="unknown key 'sped'"):
        shapetrack.mc(scenario, tmp_path / "x", sweep={"ego.motion.start.sped": [1]})
    assert not (tmp_path / "x").exists()


def test_run_and_mc_refuse_a_folder_of_another_kind(scenarios, tmp_path):
    # Issue 29, folder kinds: as the commands do, before anything in the folder changes.
    scenario = scenarios / "crash.yaml"
    shapetrack.mc(scenario, tmp_path / "batch", runs=1, trackers=["kf"], report=False)
    before = sorted(p.name for p in (tmp_path / "batch").iterdir())
    with pytest.raises(shapetrack.InputError, match="is a Monte-Carlo \\(mc\\) folder, and run writes a run folder"):
        shapetrack.run(scenario, tmp_path / "batch", trackers=["kf"], report=False)
    assert sorted(p.name for p in (tmp_path / "batch").iterdir()) == before
    shapetrack.run(scenario, tmp_path / "one", trackers=["kf"], report=False)
    with pytest.raises(shapetrack.InputError, match="is a run folder, and mc writes a Monte-Carlo \\(mc\\) folder"):
        shapetrack.mc(scenario, tmp_path / "one", runs=1, trackers=["kf"], report=False)
    assert (tmp_path / "one" / ".shapetrack-folder").read_text() == "run\n"
