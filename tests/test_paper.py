import re
from pathlib import Path

import pytest

from des_robot.cli import main
from des_robot.paper import build
from des_robot.paper.inputs import input_file, inputs_root


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    index = build(out)
    return out, index.read_text(), (out / "index.md").read_text()


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_every_entry_names_its_section_and_its_images_exist(report):
    out, html_text, md = report
    titles = re.findall(r"^## (.+)$", md, flags=re.M)
    sections = re.findall(r"^\*Paper: (.+)\*$", md, flags=re.M)
    assert len(titles) == len(sections) >= 9
    for needed in ("Figure 13", "Figure 14", "Table 1", "Figures 15 and 16", "Figure 17",
                   "Figure 18", "Figure 19", "Tolerance"):
        assert any(t.startswith(needed) for t in titles), needed
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(images) >= 8
    for image in images:
        assert (out / image).stat().st_size > 1000, image
    assert html_text.count("<h2>") == len(titles)
    assert all(f'src="{img}"' in html_text for img in images)


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_each_experiment_links_its_replay_page(report):
    out, html_text, md = report
    links = re.findall(r"\[replay: [^\]]+\]\(([^)]+)\)", md)
    # experiments 1-2 in both worlds, and the emergency exit (issue 23)
    assert sorted(links) == ["emergency/view.html",
                             "experiment1-hallway/view.html", "experiment1-lab/view.html",
                             "experiment2-hallway/view.html", "experiment2-lab/view.html"]
    for link in links:
        page = (out / link).read_text(encoding="utf-8")
        assert page.lower().startswith("<!doctype html>")
        assert f'href="{link}"' in html_text


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_the_report_carries_measured_numbers_not_placeholders(report):
    _, _, md = report
    # 8 model checks, 4 per LABMATE supervisor, the scout's 6 and the AGV's 12 ("another
    # robot")
    assert md.count("| pass |") == 34
    runs = re.findall(r"(\d+) simulated seconds, ([\d.]+) m travelled", md)
    assert len(runs) == 7  # experiments 1-2 in two worlds, the scout in two, the AGV in one
    assert all(float(d) > 1.0 for _, d in runs)
    assert "0 collisions" in md
    assert "TURN-LEFT 45 / TURN-RIGHT 45" in md  # Table 1 rendered from the model


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_missing_parts_are_flagged_not_faked(report):
    _, _, md = report
    for line in re.findall(r"\*\*Not available yet:\*\* (.+)", md):
        assert line.endswith(".")
    # whatever is flagged missing has no image under it
    for block in md.split("\n## ")[1:]:
        if "Not available yet" in block:
            assert "![" not in block


def test_cli_runs_the_build_and_reports_where(tmp_path, capsys, monkeypatch):
    # the build itself is exercised by the fixture above; here only the command's wiring
    import des_robot.paper as paper

    seen = {}

    def fake_build(out, *, seed, progress):
        seen.update(out=out, seed=seed)
        return Path(out) / "index.html"

    monkeypatch.setattr(paper, "build", fake_build)
    assert main(["paper", "--out", str(tmp_path), "--seed", "3"]) == 0
    assert seen == {"out": str(tmp_path), "seed": 3}
    assert f"report: {tmp_path / 'index.html'}" in capsys.readouterr().out


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_timing_comparison_is_in_the_report(report):
    out, _, md = report
    equal = md.split("## Timing on equal hardware: distributed against centralized control")[1]
    equal = equal.split("\n## ")[0]
    assert "Not available yet" not in equal
    assert "5 replications" in equal
    assert "95 % confidence interval" in equal
    for scheme in ("centralized", "distributed"):
        for io in ("serial", "parallel"):
            assert f"| {scheme} | 8 | {io} |" in equal
    more = md.split("## Timing with more processors for the distributed scheme")[1]
    more = more.split("\n## ")[0]
    assert "| distributed, 4 processors | 48 | parallel |" in more
    assert "| centralized, 1 processor | 48 | parallel |" in more
    # 3 sensor counts x 2 I/O modes x 5 replications, for 2 schemes, then the distributed one
    assert (out / "timing" / "results.jsonl").read_text().count("\n") == 60
    assert (out / "timing-processors" / "results.jsonl").read_text().count("\n") == 30


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_figures_3_to_10_and_the_scene_models_are_in_the_report(report):
    _, _, md = report
    titles = re.findall(r"^## (.+)$", md, flags=re.M)
    for n in range(3, 11):
        assert any(t.startswith(f"Figure {n}:") for t in titles), n
    assert "The sideways probability under other scene models" in titles
    # Figure 13 as the paper draws it: the queries are a note, not edges
    assert "named in a note" in md


def test_the_papers_inputs_are_found_and_load():
    from des_robot.core.loader import load_model
    from des_robot.experiments.scenario import load_scenario

    root = inputs_root()
    assert load_model(input_file("models", "labmate.py")).name
    for name in ("experiment1", "experiment2", "experiment3", "experiment4", "timing"):
        assert load_scenario(root / "sim" / f"{name}.py").name == name


@pytest.mark.slow  # two 600 s runs of the scout (8-20 s, with the machine loaded)
def test_another_robot_section_is_made_from_the_scouts_model(tmp_path):
    from des_robot.paper.another_robot import another_robot_entries

    entries = another_robot_entries(tmp_path, 0)
    assert [e.title for e in entries][:2] == ["The same tool, another robot: the scout",
                                              "The scout's reaction table (avoid)"]
    assert all(not e.missing for e in entries)
    assert "16 sonars in two fans" in entries[0].text
    assert "rest state called REST" in entries[0].text
    for e in entries:
        for image in e.images:
            assert (tmp_path / image).is_file()
    runs = [e for e in entries if e.title.startswith("The scout in the")]
    assert len(runs) == 2
    assert all(" 0 collisions" in e.text for e in runs)


@pytest.mark.slow  # builds the whole paper (about 30 s)
def test_the_proved_worst_case_is_beside_the_simulated_one(report):
    _, _, md = report
    block = md.split("## Proved worst-case reaction time (timed verification)")[1]
    block = block.split("\n## ")[0]
    for n in (8, 24, 48):
        for io in ("serial", "parallel"):
            m = re.search(rf"^\| {n} \| {io} \| (\d+) \| \d+ \| ([^|]+) \| [\d.]+ \| 5 \|",
                          block, re.M)
            assert m, (n, io)
            proved, replayed = float(m.group(1)), m.group(2).strip()
            if n == 48:  # 7.5 degrees apart, 11-degree half-cones
                assert replayed == "- (cones overlap)"
            else:  # the witness, replayed in the simulator, within 1 ms of the proof
                assert proved - 1 <= float(replayed) <= proved, (n, io, replayed)
    assert "No simulated reaction exceeds the proved worst case." in block
    assert "Not proved yet: the distributed scheme's worst case." in block
