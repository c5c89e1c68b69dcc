"""Sweeps: the grid, resuming an interrupted sweep, the summary, and the Dask executor."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from des_robot.cli.timing_vary import parse_vary
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.runner import RunSpec, run
from des_robot.studies.timing.summary import summarize, summary_markdown
from des_robot.studies.timing.sweep import (
    RESULTS,
    ExecutorUnavailable,
    SweepError,
    dask_executor,
    read_results,
    sweep,
)

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "labmate.py"
LAB = ROOT / "sim" / "worlds" / "lab.json"

FLAKY = f"""
from pathlib import Path
from des_robot import Scenario, custom
from des_robot.studies.timing import SCHEMES, Scheme, SensorCosts, centralized

MARKER = Path(__file__).with_name("broken")

def probe(ctx):
    if MARKER.exists() and len(ctx.ring()) == 16:
        raise RuntimeError("transducer 16 is broken")
    while True:
        yield ctx.env.timeout(10.0)

costs = SensorCosts(read=0.001, interpret=0.001)
schemes = {{**SCHEMES, "flaky": Scheme(
    "flaky", lambda c: [centralized(c), custom("probe", probe, priority=5)],
    {{"central": "central"}}, bound="centralized")}}
scenario = Scenario(name="flaky", model={str(MODEL)!r}, world={str(LAB)!r}, clients=[],
                    until=20.0)
"""


@pytest.fixture
def study(tmp_path) -> Path:
    path = tmp_path / "flaky.py"
    path.write_text(FLAKY, encoding="utf-8")
    return path


def grid(path: Path, sensors=(8, 12), scheme=("flaky",), reps=2, until=15.0) -> Grid:
    return Grid(path, {"scheme": list(scheme), "sensors": list(sensors), "processors": [1]},
                reps, until)


def keys(path: Path) -> list[str]:
    return [r["key"] for r in read_results(path)]


# -- the grid -----------------------------------------------------------------------------------


def test_the_grid_makes_every_combination_with_one_seed_per_replication(study):
    g = Grid(study, {"scheme": ["a", "b"], "sensors": [8, 12, 24], "processors": [1, 2]}, 3,
             60.0)
    specs = g.specs()
    assert len(specs) == 2 * 3 * 2 * 3
    assert sorted({s.replication for s in specs}) == [0, 1, 2]
    assert len({s.key("x") for s in specs}) == len(specs)
    assert g.varied == ["scheme", "sensors", "processors"]


@pytest.mark.parametrize(("item", "message"), [
    ("bogus=1", r"--vary parameter 'bogus' must be one of \['sensors'"),
    ("sensors=8,a", r"--vary sensors: 'a' is not a whole number"),
    ("sensors=6", r"--vary sensors=6: the number of sensors must be a positive multiple of 4"),
    ("processors=-1", r"--vary processors=-1: must be >= 0"),
    ("scheme=magic", r"--vary scheme: scheme 'magic' must be one of \['flaky'\]"),
    ("sensors", r"expected NAME=V1,V2"),
    ("sensors=", r"--vary sensors: no values given"),
    ("read_time=fast", r"--vary read_time: 'fast' is not a number"),
    ("decision_time=-0.1", r"--vary decision_time=-0.1: must be a finite number >= 0"),
])
def test_bad_vary_options_name_the_option(item, message):
    with pytest.raises(ValueError, match=message):
        parse_vary([item], schemes=["flaky"])


def test_a_parameter_varied_twice_is_refused():
    with pytest.raises(ValueError, match="--vary sensors is given twice"):
        parse_vary(["sensors=8", "sensors=12"], schemes=[])


def test_vary_accepts_timing_parameters_and_dashes():
    axes = parse_vary(["message-latency=0.005,0.05", "sensors=8,8,12"], schemes=[])
    assert axes == {"message_latency": [0.005, 0.05], "sensors": [8, 12]}


@pytest.mark.parametrize(("reps", "until", "message"), [
    (0, 10.0, "--replications must be a whole number >= 1"),
    (1, 0.0, "--until must be a positive number"),
])
def test_bad_grids_are_refused(study, reps, until, message):
    with pytest.raises(ValueError, match=message):
        grid(study, reps=reps, until=until)


# -- running, resuming ---------------------------------------------------------------------------


def test_runs_are_reproducible():
    spec = RunSpec(str(ROOT / "sim" / "timing.py"), "distributed", 12, 1, 3, 20.0)
    a, b = run(spec), run(spec)
    a.pop("wall_seconds")
    b.pop("wall_seconds")
    assert a == b
    assert a["seed"] == 3


def test_a_sweep_of_part_of_the_grid_resumes_with_the_rest(study, tmp_path):
    out = tmp_path / "out"
    seen: list[tuple[int, int]] = []
    first = sweep(grid(study, sensors=(8,)), out, workers=2,
                  progress=lambda d, t: seen.append((d, t)))
    assert (first.ran, first.skipped) == (2, 0)
    assert seen[0] == (0, 2)
    assert seen[-1] == (2, 2)
    second = sweep(grid(study, sensors=(8, 12)), out, workers=2)
    assert (second.ran, second.skipped) == (2, 2)
    assert len(second.rows) == 4
    again = sweep(grid(study, sensors=(8, 12)), out, workers=2)
    assert again.ran == 0
    assert len(keys(out / RESULTS)) == 4 == len(set(keys(out / RESULTS)))


def test_a_sweep_stopped_by_a_failing_run_loses_nothing_and_resumes(study, tmp_path):
    out = tmp_path / "out"
    (study.parent / "broken").write_text("", encoding="utf-8")
    g = grid(study, sensors=(8, 12, 16))
    with pytest.raises(SweepError, match=r"run scheme=flaky, sensors=16, processors=1, "
                                         r"replication \d failed: SimulationError: .*"
                                         r"transducer 16 is broken") as info:
        sweep(g, out, workers=2)
    kept = keys(out / RESULTS)
    assert info.value.done == len(kept) >= 4  # every run that finished is in the file
    assert all('"sensors": 16' not in k for k in kept)
    (study.parent / "broken").unlink()
    resumed = sweep(g, out, workers=2)
    assert resumed.ran == 6 - len(kept)
    assert resumed.skipped == len(kept)
    assert len(set(keys(out / RESULTS))) == 6 == len(keys(out / RESULTS))


def test_a_line_cut_short_by_an_interruption_is_ignored_and_repaired(study, tmp_path):
    out = tmp_path / "out"
    sweep(grid(study, sensors=(8,), reps=1), out, workers=1)
    with open(out / RESULTS, "a", encoding="utf-8") as fh:
        fh.write('{"key": "half a li')
    assert len(read_results(out / RESULTS)) == 1
    result = sweep(grid(study, sensors=(8, 12), reps=1), out, workers=1)
    assert result.ran == 1
    assert len(read_results(out / RESULTS)) == 2


# -- the summary ----------------------------------------------------------------------------------


def test_the_summary_has_a_row_per_scheme_and_point_with_confidence_intervals(tmp_path):
    g = Grid(ROOT / "sim" / "timing.py",
             {"scheme": ["centralized", "distributed"], "sensors": [8, 24], "processors": [2]},
             2, 30.0)
    result = sweep(g, tmp_path, workers=2)
    entries = summarize(result.rows, g.axes)
    assert [(e["params"]["scheme"], e["params"]["sensors"]) for e in entries] == [
        ("centralized", 8), ("centralized", 24), ("distributed", 8), ("distributed", 24)]
    for e in entries:
        assert e["replications"] == 2
        assert e["seeds"] == [0, 1]
        rt = e["response_time"]["mean"]
        values = [r["response_time"]["mean"] for r in result.rows if r["params"] == e["params"]]
        assert rt["mean"] == pytest.approx(sum(values) / 2)
        assert rt["ci95"] is not None
        assert rt["worst"] == max(values)
        assert e["bound_holds"] is True
    md = summary_markdown(entries, g.axes)
    # the confidence level and the replications first, a blank line, then the table
    note, blank, *rest = md.splitlines()
    assert "95 % confidence interval" in note
    assert "over 2 replications" in note
    assert blank == ""
    table = rest[:rest.index("")]
    assert len(table) == 2 + len(entries)
    # then the paper's claim and one verdict per number of processors (here one: 2)
    claim, verdicts = rest[len(table) + 1], rest[len(table) + 3:]
    assert claim.startswith("The paper's claim (Section 1)")
    assert len(verdicts) == 1
    assert verdicts[0].startswith("- 2 processors, which only the distributed scheme can use")
    assert table[0].startswith("| scheme | sensors | response mean")
    assert all(row.endswith(f"| {e['collisions']} ({e['runs_with_collisions']}) |")
               for row, e in zip(table[2:], entries, strict=True))


# -- Dask ----------------------------------------------------------------------------------------


def test_a_sweep_on_a_dask_cluster_gives_the_same_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    g = Grid(ROOT / "sim" / "timing.py",
             {"scheme": ["centralized", "distributed"], "sensors": [8, 24], "processors": [1]},
             1, 20.0)
    local = sweep(g, tmp_path / "local", workers=2)
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                  dashboard_address=None) as cluster, \
            dask_executor(cluster.scheduler_address) as ex:
        remote = sweep(g, tmp_path / "dask", executor=ex)
    assert remote.ran == 4

    def strip(rows):
        return {r["key"]: {k: v for k, v in r.items() if k != "wall_seconds"} for r in rows}

    assert strip(remote.rows) == strip(local.rows)
    lines = (tmp_path / "dask" / RESULTS).read_text(encoding="utf-8").splitlines()
    assert [json.loads(x)["key"] for x in lines] == [r["key"] for r in read_results(
        tmp_path / "dask" / RESULTS)]


def test_no_dask_scheduler_at_the_address_is_one_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ExecutorUnavailable, match=r"no Dask scheduler answers at "
                                                  r"'tcp://127.0.0.1:9': .*"), \
            dask_executor("tcp://127.0.0.1:9", timeout=0.5):
        pass


def test_missing_dask_is_one_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ExecutorUnavailable, match=r"--dask needs the 'distributed' package; "
                                                  r"install it with pip install"), \
            dask_executor("tcp://127.0.0.1:8786"):
        pass


# -- never mixing data: the configuration digest, the lock, the workers' lifetime --------------


def test_a_folder_of_another_configuration_is_refused_and_force_starts_afresh(study, tmp_path):
    from des_robot.studies.timing.sweep import SweepRefused, configuration

    out = tmp_path / "out"
    g = grid(study, sensors=(8,), reps=1, until=5.0)
    first = configuration(g)
    sweep(g, out, workers=1)
    assert {r["config"] for r in read_results(out / RESULTS)} == {first}
    assert all(f'"config": "{first}"' in k for k in keys(out / RESULTS))
    # ten times the sensor costs: the same grid point, another configuration
    study.write_text(FLAKY.replace("read=0.001, interpret=0.001", "read=0.01, interpret=0.01"),
                     encoding="utf-8")
    assert configuration(g) != first
    refused = rf"{re.escape(str(out))}: holds results of another configuration \(digest {first}"
    with pytest.raises(SweepRefused, match=refused):
        sweep(g, out, workers=1)
    assert len(read_results(out / RESULTS)) == 1  # nothing was touched
    again = sweep(g, out, workers=1, force=True)
    assert (again.ran, again.skipped) == (1, 0)
    assert {r["config"] for r in read_results(out / RESULTS)} == {configuration(g)}


def test_a_model_or_world_edit_changes_the_configuration(tmp_path):
    from des_robot.studies.timing.sweep import configuration

    (tmp_path / "worlds").mkdir()
    world = json.loads(LAB.read_text(encoding="utf-8"))
    (tmp_path / "worlds" / "w.json").write_text(json.dumps(world), encoding="utf-8")
    model = tmp_path / "m.py"
    model.write_text(MODEL.read_text(encoding="utf-8"), encoding="utf-8")
    path = tmp_path / "s.py"
    path.write_text(FLAKY.replace(repr(str(MODEL)), "'m.py'").replace(repr(str(LAB)), "'w'"),
                    encoding="utf-8")
    g = grid(path, sensors=(8,), reps=1)
    base = configuration(g)
    model.write_text(model.read_text(encoding="utf-8") + "\n# edited\n", encoding="utf-8")
    assert configuration(g) != base
    after_model = configuration(g)
    world["obstacles"] = world["obstacles"][:-1]
    (tmp_path / "worlds" / "w.json").write_text(json.dumps(world), encoding="utf-8")
    from des_robot.studies.timing import runner
    runner._WORLDS.clear()  # the world is loaded once per process; a new sweep reloads it
    assert configuration(g) != after_model


LOCKER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, b"4242\\n")
print("locked", flush=True)
time.sleep(60)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="flock is POSIX")
def test_a_second_sweep_into_a_locked_folder_stops_in_one_line(study, tmp_path, capsys):
    import subprocess

    from des_robot.cli import main

    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", LOCKER, str(out / ".sweep.lock")],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None
        assert holder.stdout.readline().strip() == "locked"
        code = main(["timing", str(study), "--vary", "scheme=flaky", "--vary", "sensors=8",
                     "--replications", "1", "--until", "5", "--workers", "1", "--out",
                     str(out)])
        err = capsys.readouterr().err
        assert code == 2
        assert err.count("\n") == 1
        assert err.startswith(f"error: {out}: another sweep "
                                                       f"(process 4242) is writing")
        assert not (out / RESULTS).exists()
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    # the holder gone, its lock is gone with it
    assert sweep(grid(study, sensors=(8,), reps=1, until=5.0), out, workers=1).ran == 1


def _children(pid: int) -> list[int]:
    """Every descendant of ``pid`` (read from /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(stat[1]) == pid:
            out += [int(entry.name), *_children(int(entry.name))]
    return out


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_workers_exit_when_the_sweep_process_is_killed_alone(tmp_path):
    import os
    import signal
    import subprocess
    import time

    scenario = ROOT / "sim" / "timing.py"
    sweeper = subprocess.Popen(
        [sys.executable, "-m", "des_robot.cli.main", "timing", str(scenario), "--vary",
         "sensors=8,12,16,24", "--replications", "2", "--until", "5000", "--workers", "2",
         "--out", str(tmp_path / "out")], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 90
        kids: list[int] = []
        while time.monotonic() < deadline and len(kids) < 3:  # forkserver and two workers
            time.sleep(0.5)
            kids = _children(sweeper.pid)
        assert len(kids) >= 3, kids
    finally:
        os.kill(sweeper.pid, signal.SIGKILL)  # the parent alone: no signal to its children
        sweeper.wait()
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and any(_running(k) for k in kids):
        time.sleep(0.25)
    alive = [k for k in kids if _running(k)]
    for k in alive:  # do not leave them behind if the test fails
        os.kill(k, signal.SIGKILL)
    assert alive == []
