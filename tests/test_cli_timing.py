"""``des-robot timing``: the files it writes, resuming, and one-line errors for bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers import assert_one_line_error

import des_robot.studies.timing.sweep as sweep_module
from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "sim" / "timing.py"
OUTPUTS = ("results.jsonl", "summary.md", "summary.json", "response_time.png",
           "reaction_latency.png")


def timing(capsys, *args) -> tuple[int, str, str]:
    code = main(["timing", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_help_has_an_example(capsys):
    with pytest.raises(SystemExit) as info:
        main(["timing", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "des-robot timing sim/timing.py --vary sensors=8,12,24,48" in out
    assert "--dask" in out
    assert "--replications" in out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("timing") / "sweep"
    args = ["timing", str(SCENARIO), "--vary", "sensors=8,24", "--vary", "processors=1,2",
            "--replications", "2", "--until", "20", "--workers", "2", "--out", str(out)]
    return main(args), out, args


def test_a_sweep_writes_results_summary_and_plots(swept, capsys):
    code, out, _ = swept
    assert code == 0
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0, name
    rows = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 2 * 2 * 2 * 2  # schemes x sensors x processors x replications
    summary = json.loads((out / "summary.json").read_text())
    assert summary["axes"] == {"sensors": [8, 24], "processors": [1, 2],
                               "scheme": ["centralized", "distributed"]}
    assert len(summary["points"]) == 8
    md = (out / "summary.md").read_text()
    assert "Assumptions:" in md
    assert "interpret 3 ms" in md
    assert (out / "response_time.png").read_bytes()[:4] == b"\x89PNG"


def test_the_same_sweep_again_runs_nothing(swept, capsys):
    _, out, args = swept
    capsys.readouterr()
    assert main(args) == 0
    stdout = capsys.readouterr().out
    assert stdout.startswith("0 runs made, 16 already in")
    assert f"outputs in {out}/" in stdout


def test_a_failing_run_exits_1_keeping_the_finished_runs(tmp_path, capsys):
    scenario = tmp_path / "bad.py"
    scenario.write_text(
        "from des_robot import Scenario, custom\n"
        "from des_robot.studies.timing import Scheme\n"
        "def oops(ctx):\n"
        "    raise RuntimeError('no sonar')\n"
        "    yield\n"
        "schemes = {'oops': Scheme('oops', lambda c: [custom('oops', oops, priority=2)])}\n"
        f"scenario = Scenario(name='bad', model={str(ROOT / 'models' / 'labmate.py')!r},\n"
        f"                    world={str(ROOT / 'sim' / 'worlds' / 'lab.json')!r},\n"
        "                    clients=[], until=5.0)\n", encoding="utf-8")
    code, _, err = timing(capsys, scenario, "--replications", "1", "--workers", "1",
                          "--out", tmp_path / "o")
    assert code == 1
    assert_one_line_error(err, r"run scheme=oops, sensors=24, processors=0, replication 0 "
                               r"failed: SimulationError: .*no sonar.*run the same command "
                               r"again to resume")


@pytest.mark.parametrize(("args", "pattern"), [
    (["--vary", "speed=1"], r"--vary parameter 'speed' must be one of"),
    (["--vary", "sensors=8,x"], r"--vary sensors: 'x' is not a whole number"),
    (["--vary", "sensors=6,12"], r"--vary sensors=6: .*multiple of 4"),
    (["--vary", "processors=1.5"], r"'1.5' is not a whole number"),
    (["--vary", "scheme=hybrid"], r"scheme 'hybrid' must be one of "
                                  r"\['centralized', 'distributed'\]"),
    (["--vary", "io=usb"], r"--vary io: I/O mode 'usb' must be one of "
                           r"\['serial', 'parallel'\]"),
    (["--replications", "0"], r"--replications must be >= 1, got 0"),
    (["--replications", "three"], r"--replications: 'three' is not a whole number"),
    (["--until", "-5"], r"--until must be > 0, got -5"),
    (["--until", "soon"], r"--until: 'soon' is not a number"),
    (["--workers", "0"], r"--workers must be >= 1"),
    (["--workers", "2", "--dask", "tcp://127.0.0.1:8786"], r"either --workers .* or --dask"),
    (["--world", "moon"], r"moon"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, args, pattern):
    code, _out, err = timing(capsys, SCENARIO, *args, "--out", tmp_path)
    assert code == 2
    assert_one_line_error(err, pattern)
    assert not (tmp_path / "results.jsonl").exists()


def test_a_missing_scenario_is_one_line_and_exit_2(capsys, tmp_path):
    code, _, err = timing(capsys, tmp_path / "nope.py", "--out", tmp_path)
    assert code == 2
    assert_one_line_error(err, r"nope.py: no such file")


def test_a_scenario_without_a_scenario_is_one_line(capsys, tmp_path):
    path = tmp_path / "empty.py"
    path.write_text("x = 1\n", encoding="utf-8")
    code, _, err = timing(capsys, path, "--out", tmp_path)
    assert code == 2
    assert_one_line_error(err, r"defines no `scenario = Scenario\(...\)`")


def test_a_dask_address_that_does_not_answer_is_one_line(capsys, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(sweep_module, "DASK_TIMEOUT", 0.5)
    code, _, err = timing(capsys, SCENARIO, "--vary", "sensors=8", "--replications", "1",
                          "--until", "5", "--dask", "tcp://127.0.0.1:9", "--out", tmp_path)
    assert code == 2
    assert_one_line_error(err, r"no Dask scheduler answers at 'tcp://127.0.0.1:9'")


def test_the_timing_scenario_also_runs_with_des_robot_run(tmp_path, capsys):
    code = main(["run", str(SCENARIO), "--until", "10", "--out", str(tmp_path)])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["commands_selected"]) == {"collision-avoidance", "navigator"}


def test_the_progress_bar_counts_runs_on_a_terminal(capsys):
    from des_robot.cli.timing import _progress

    tick, stop = _progress(True)
    tick(0, 4)
    tick(4, 4)
    stop()
    quiet_tick, quiet_stop = _progress(False)
    quiet_tick(1, 2)
    quiet_stop()
    assert capsys.readouterr().out == ""


def _study(tmp_path, model: Path) -> Path:
    scenario = tmp_path / "study.py"
    scenario.write_text(
        "from des_robot import Scenario\n"
        "from des_robot.studies.timing import SCHEMES, SensorCosts, distributed\n"
        "costs = SensorCosts(read=0.002, interpret=0.003)\n"
        "schemes = SCHEMES\n"
        f"scenario = Scenario(name='study', model={str(model)!r}, world='lab',\n"
        "                    clients=distributed(costs), until=5.0)\n", encoding="utf-8")
    return scenario


def test_a_model_lacking_what_the_study_needs_is_bad_input(tmp_path, capsys):
    # the scout's ring is two fans, not the even ring the study re-spaces: varying its sensors
    # is refused (the study itself runs on the ring as declared): exit 2, no resume
    scenario = _study(tmp_path, ROOT / "models" / "scout.py")
    code, _, err = timing(capsys, scenario, "--vary", "sensors=8,16", "--replications", "1",
                          "--out", tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, r"study\.py: --vary sensors=8 \(model 'scout' has 16\): "
                               r"varying the number of sensors re-spaces an evenly spaced ring")
    assert "resume" not in err
    assert not (tmp_path / "o" / "results.jsonl").exists()


def test_the_study_runs_on_another_robot(tmp_path, capsys):
    import re

    docs = (ROOT / "docs" / "robots.md").read_text(encoding="utf-8")
    model = tmp_path / "rover.py"
    model.write_text(re.findall(r"```python\n(.*?)```", docs, re.S)[0], encoding="utf-8")
    code, _, err = timing(capsys, _study(tmp_path, model), "--replications", "1",
                            "--workers", "1", "--until", "5", "--out", tmp_path / "o")
    assert code == 0, err
    rows = [json.loads(line) for line in
            (tmp_path / "o" / "results.jsonl").read_text(encoding="utf-8").splitlines()]
    assert {r["params"]["scheme"] for r in rows} == {"centralized", "distributed"}
    assert {r["params"]["sensors"] for r in rows} == {8}
