"""The trace's records: cleaned, streamed to a file, read back, byte-identical."""

from __future__ import annotations

import json
import math

from des_robot.trace import Trace, read_trace


def test_trace_records_start_with_t_and_kind_and_are_cleaned():
    tr = Trace()
    rec = tr.emit(0.1 + 0.2, "motion", x=-0.0, v=math.nan, w=math.inf, path=[(1.0000000001, 2)])
    assert list(rec)[:2] == ["t", "kind"]
    assert rec == {"t": 0.3, "kind": "motion", "x": 0.0, "v": None, "w": None,
                   "path": [[1.0, 2]]}
    assert tr.records == [rec]
    assert tr.of("motion") == [rec]
    assert tr.counts == {"motion": 1}


def test_trace_streams_every_record_to_its_file(tmp_path):
    path = tmp_path / "deep" / "trace.jsonl"
    tr = Trace(path, keep=False)
    emitted = [tr.emit(0.5, "command", client="a", arg=None), tr.emit(1.0, "end", state="IDLE")]
    tr.write_raw(0.75, "scan", "ranges", [1.5, 2.0])
    tr.close()
    tr.close()  # closing twice is harmless
    assert tr.records == []  # keep=False: nothing held in memory
    assert tr.counts == {"command": 1, "end": 1, "scan": 1}
    lines = path.read_text(encoding="utf-8").splitlines()
    assert [json.loads(x) for x in lines] == [emitted[0], emitted[1],
                                              {"t": 0.75, "kind": "scan", "ranges": [1.5, 2.0]}]
    assert all(" " not in x for x in lines)  # compact separators
    assert list(read_trace(path)) == [json.loads(x) for x in lines]


def test_read_trace_skips_blank_lines(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text('{"t":0,"kind":"start"}\n\n  \n{"t":1,"kind":"end"}\n', encoding="utf-8")
    assert [r["kind"] for r in read_trace(path)] == ["start", "end"]


def test_trace_output_is_byte_identical_for_the_same_records(tmp_path):
    def write(path):
        tr = Trace(path)
        for i in range(50):
            tr.emit(i / 7, "select", client="c", priority=i % 10 + 1, arg=math.pi * i,
                    losers=[{"client": "d", "arg": 1 / (i + 1)}])
        tr.write_raw(8.0, "scan", "ranges", [0.1, 0.2])
        tr.close()
        return path.read_bytes()

    assert write(tmp_path / "a.jsonl") == write(tmp_path / "b.jsonl")
