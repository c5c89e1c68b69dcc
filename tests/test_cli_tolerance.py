"""The ``des-robot tolerance`` CLI: its tables, JSON in SI units, inches, errors and help."""

from __future__ import annotations

import argparse
import json

import pytest
from helpers import T_M, TAN, WIDTH_1, Y

from des_robot.cli.tolerance import main, register


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_region_table(capsys):
    code, out, err = run(capsys, "region", "2.0")
    assert code == 0
    assert err == ""
    assert "width 2z" in out
    assert "0.777521" in out
    # t_m = 2 y_max / v_s with the LABMATE model's 343 m/s (the simulated ring's)
    assert "0.0623907" in out


def test_cli_region_json_is_si(capsys):
    code, out, _ = run(capsys, "region", "2.0", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["width_m"] == pytest.approx(WIDTH_1)
    assert data["t_m_s"] == pytest.approx(2 * 10.7 / 343.0)
    code, out, _ = run(capsys, "region", "2.0", "--json", "--temperature", "20")
    assert json.loads(out)["t_m_s"] == pytest.approx(T_M)


def test_cli_accepts_inches(capsys):
    # 80 in = 2.032 m: z = 2.032 tan(11 deg) = 0.394980 m = 15.5504 in.
    code, out, _ = run(capsys, "region", "80", "--unit", "in")
    assert code == 0
    assert "15.5504  in" in out
    code, out, _ = run(capsys, "region", "80", "--unit", "in", "--json")
    assert json.loads(out)["z_m"] == pytest.approx(2.032 * TAN)


@pytest.mark.parametrize(
    ("argv", "key", "value"),
    [
        (("approach", "2", "0.5"), "width_m", 2 * 1.5 * TAN),
        (("sideways", "2", "0.1"), "overlap_m", WIDTH_1 - 0.1),
        # the overlap distance d_o grows with the ring radius: the LABMATE model's 0.38 m
        # gives 0.38 / 0.3 times what a 0.3 m ring gives
        (("rotate", "2", "5"), "d_o_m", 0.0869051 * 0.38 / 0.3),
        (("rotate", "2", "5", "--radius", "0.3"), "d_o_m", 0.0869051),
        (("ring", "2", "--sensors", "24"), "d_o_m", 0.6296370 * 0.38 / 0.3),
        (("ring", "2", "--sensors", "24", "--radius", "0.3"), "d_o_m", 0.6296370),
        (("plan", "2", "--tolerance", "0.3", "--radius", "0.3", "--w-r", "0.5",
          "--temperature", "20"), "time_s", 4.269093),
        (("plan", "2", "--deadline", "3", "--radius", "0.3", "--w-r", "0.5",
          "--temperature", "20"), "tolerance_m", 0.448012),
    ],
)
def test_cli_subcommands_json(capsys, argv, key, value):
    code, out, _ = run(capsys, *argv, "--json")
    assert code == 0
    assert json.loads(out)[key] == pytest.approx(value, abs=1e-6)


def test_cli_plan_lists_the_steps(capsys):
    code, out, _ = run(capsys, "plan", "2", "--tolerance", "0.3")
    assert code == 0
    assert "approach" in out
    assert "go forward 1.2283 m" in out
    code, out, _ = run(capsys, "plan", "2", "--tolerance", "0.3", "--json")
    steps = json.loads(out)["steps"]
    assert [s["step"] for s in steps] == ["read", "move", "read"]


def test_cli_case_analysis_regions(capsys):
    code, out, _ = run(capsys, "sideways", "2", "0.3", "--y-new", "3", "--json")
    assert code == 0
    (region,) = json.loads(out)["regions"]
    assert region["width_m"] == pytest.approx(0.3)
    assert region["intervals_m"][0][0] == pytest.approx(-Y * TAN)
    assert region["probability_assumes"].startswith("a static scene")


def test_cli_names_the_scene_assumption_beside_each_probability(capsys):
    code, out, _ = run(capsys, "sideways", "2", "0.2", "--y-new", "2", "--json")
    assert code == 0
    data = json.loads(out)
    assert "union of the two footprints" in data["probability_assumes"]
    assert all("union" in r["probability_assumes"] for r in data["regions"])
    _, table, _ = run(capsys, "ring", "2")
    lines = table.splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("probability in overlap"))
    assert "uniform over the union" in lines[at + 1]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("region", "20"), "outside the sensor range"),
        (("rotate", "2", "30"), "beyond its limit 2*theta"),
        (("ring", "2", "--sensors", "12"), "need N >= 17"),
        (("plan", "2", "--tolerance", "0.01"), "below the physical limit 2*x_min"),
        (("plan", "2", "--deadline", "0.01"), "t_m = 2*y_max/v_s"),
        (("plan", "2", "--tolerance", "0.3", "--strategies", "fly"), "must be one of"),
        (("region", "2", "--theta", "95"), "theta must be in (0, 90) degrees"),
    ],
)
def test_cli_bad_input_is_one_error_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.startswith("error: ")
    assert err.count("\n") == 1
    assert message in err
    assert "Traceback" not in err


def test_cli_argparse_errors_exit_2(capsys):
    code, _, err = run(capsys, "region", "two")
    assert code == 2
    assert "invalid float value" in err
    code, _, err = run(capsys, "plan", "2")
    assert code == 2
    assert "one of the arguments --tolerance --deadline is required" in err


@pytest.mark.parametrize("name", ["region", "approach", "sideways", "rotate", "ring", "plan"])
def test_cli_help_has_an_example(capsys, name):
    code, out, _ = run(capsys, name, "--help")
    assert code == 0
    assert f"example: des-robot tolerance {name}" in out


def test_register_adds_the_tolerance_subcommand(capsys):
    parser = argparse.ArgumentParser(prog="des-robot")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["tolerance", "ring", "2", "--json"])
    assert args.func(args) == 0
    assert json.loads(capsys.readouterr().out)["n_sensors"] == 24
