"""Sweeps stopped by signals, and results files that are damaged or not files (issue 25).

A real ``des-robot timing`` is started in a subprocess and stopped with SIGINT or SIGTERM
once it has written a row: it must exit within a few seconds with one ``error:`` line and
128 + the signal's number, keep its finished rows, and resume to the end. One sweep is
started with SIGINT ignored, as a script's background job inherits it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from des_robot.cli import main
from des_robot.errors import SweepRefused
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.sweep import RESULTS, iter_results, read_results, sweep

ROOT = Path(__file__).resolve().parent.parent
TIMING = ROOT / "sim" / "timing.py"
REPS = 4
SWEEP = ["timing", str(TIMING), "--vary", "sensors=8", "--vary", "scheme=centralized",
         "--replications", str(REPS), "--until", "200", "--workers", "1"]
STOP_WITHIN = 6.0
"""Wall seconds from the signal to the sweep's exit (a run takes longer on this machine)."""

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _rows(path: Path) -> int:
    return len(read_results(path)) if path.exists() else 0


def _start(out: Path, *, ignore_sigint: bool = False) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def ignored() -> None:  # what `cmd &` in a script does to its job's SIGINT
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    return subprocess.Popen([sys.executable, "-m", "des_robot.cli", *SWEEP, "--out", str(out)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=ignored if ignore_sigint else None)


def _stop_after_first_row(out: Path, signum: int, *, ignore_sigint: bool = False
                          ) -> tuple[int, str, float, int]:
    """Start a sweep, send ``signum`` once a row is written: (exit, stderr, seconds, rows)."""
    proc = _start(out, ignore_sigint=ignore_sigint)
    try:
        deadline = time.monotonic() + 240
        while _rows(out / RESULTS) < 1:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished in 240 s"
            time.sleep(0.1)
        before = _rows(out / RESULTS)
        proc.send_signal(signum)
        sent = time.monotonic()
        try:
            _, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            pytest.fail("the sweep did not stop within 60 s of the signal")
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert before < REPS, "the sweep ended before the signal; make the runs longer"
    return proc.returncode, err, took, before


def _one_error_line(err: str) -> str:
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # no leaked-semaphore warning, no second message
    assert lines[0].startswith("error: sweep stopped by "), lines[0]
    return lines[0]


@pytest.mark.parametrize(("signum", "code"), [
    (signal.SIGTERM, 143),
    pytest.param(signal.SIGINT, 130, marks=pytest.mark.slow),  # as SIGTERM, and as below
], ids=["SIGTERM", "SIGINT"])
def test_a_signal_stops_a_sweep_at_once_keeping_its_rows_and_it_resumes(tmp_path, signum,
                                                                        code):
    out = tmp_path / "sweep"
    exit_code, err, took, before = _stop_after_first_row(out, signum)
    line = _one_error_line(err)
    assert exit_code == code, line
    assert took < STOP_WITHIN, f"took {took:.1f} s to stop: {line}"
    assert signal.Signals(signum).name in line
    assert str(out / RESULTS) in line
    kept = _rows(out / RESULTS)
    assert before <= kept < REPS  # the finished rows stay; the runs under way are dropped
    assert f"the {kept} finished runs are in" in line
    assert not [p for p in out.iterdir() if p.name.startswith("summary")]

    done = subprocess.run([sys.executable, "-m", "des_robot.cli", *SWEEP, "--out", str(out)],
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{REPS - kept} runs made, {kept} already in" in done.stdout
    assert _rows(out / RESULTS) == REPS
    assert len({r["key"] for r in read_results(out / RESULTS)}) == REPS


def test_a_sweep_started_with_sigint_ignored_still_stops_on_ctrl_c(tmp_path):
    out = tmp_path / "sweep"
    exit_code, err, took, _ = _stop_after_first_row(out, signal.SIGINT, ignore_sigint=True)
    line = _one_error_line(err)
    assert exit_code == 130, line
    assert took < STOP_WITHIN, f"took {took:.1f} s to stop: {line}"
    assert 1 <= _rows(out / RESULTS) < REPS


# -- damaged and non-regular results files ---------------------------------------------------


def _grid(reps: int = 2) -> Grid:
    return Grid(TIMING, {"scheme": ["centralized"], "sensors": [8], "processors": [0]},
                reps, 1.0)


def test_a_non_utf8_tail_is_skipped_named_and_resumed(tmp_path, capsys):
    out = tmp_path / "sweep"
    sweep(_grid(), out, workers=1)
    path = out / RESULTS
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(lines[0] + b'{"key": "\xff\xfe\x00 cut')  # a damaged, cut-short tail
    seen: list[str] = []
    result = sweep(_grid(), out, workers=1, damaged=seen.append)
    assert (result.ran, result.skipped) == (1, 1)
    assert seen == [f"{path}: line 2 skipped (not UTF-8; the last line, cut short); its run "
                    f"is made again"]
    assert [r["key"] for r in read_results(path)] == [r["key"] for r in result.rows]
    # the damaged bytes stay, on a line of their own; the CLI names them in one warning
    assert main(["timing", str(TIMING), "--vary", "sensors=8", "--vary", "scheme=centralized",
                 "--replications", "2", "--until", "1", "--workers", "1", "--out", str(out)]
                ) == 0
    out_text, err = capsys.readouterr()
    assert err.splitlines() == [f"warning: {path}: line 2 skipped (not UTF-8); its run is "
                                f"made again"]
    assert "0 runs made, 2 already in" in out_text


def test_many_damaged_lines_are_counted_not_listed(tmp_path, capsys):
    out = tmp_path / "sweep"
    out.mkdir()
    (out / RESULTS).write_bytes(b"not json\n" * 7)
    assert main(["timing", str(TIMING), "--vary", "sensors=8", "--vary", "scheme=centralized",
                 "--replications", "1", "--until", "1", "--workers", "1", "--out", str(out)]
                ) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 4, err
    assert err[-1] == (f"warning: 4 more damaged lines of {out}/results.jsonl skipped; their "
                       f"runs were made again")


def test_results_are_read_in_bounded_pieces(tmp_path):
    path = tmp_path / RESULTS
    row = json.dumps({"key": "k", "config": "c"}).encode()
    with open(path, "wb") as fh:
        fh.write(row + b"\n")
        fh.write(b"x" * (5 << 20) + b"\n")  # one 5 MB line: longer than a row can be
        fh.write(row + b"\n")
    seen: list[str] = []
    assert [r["key"] for r in iter_results(path, seen.append)] == ["k", "k"]
    assert len(seen) == 1
    assert "line 2 skipped (longer than 1048576 bytes)" in seen[0]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs")
def test_a_fifo_results_file_is_refused_without_opening_it(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    os.mkfifo(out / RESULTS)
    # opened for reading, a FIFO without a writer blocks for ever: the refusal comes first
    with pytest.raises(SweepRefused, match=r"results\.jsonl: a FIFO, not a results file"):
        read_results(out / RESULTS)
    with pytest.raises(SweepRefused, match="not a results file"):
        sweep(_grid(1), out, workers=1)


def test_a_folder_or_device_results_file_is_refused(tmp_path):
    (tmp_path / "a" / RESULTS).mkdir(parents=True)
    with pytest.raises(SweepRefused, match="a folder, not a results file"):
        read_results(tmp_path / "a" / RESULTS)
    if Path("/dev/full").exists():
        (tmp_path / "b").mkdir()
        (tmp_path / "b" / RESULTS).symlink_to("/dev/full")
        with pytest.raises(SweepRefused, match="a character device, not a results file"):
            sweep(_grid(1), tmp_path / "b", workers=1, force=True)
        assert (tmp_path / "b" / RESULTS).is_symlink()  # --force removes files only
