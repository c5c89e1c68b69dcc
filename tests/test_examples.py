import subprocess
import sys
from pathlib import Path

from des_robot.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_query_example_matches_its_golden_output():
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "query_labmate.py")],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout == (ROOT / "tests" / "golden" / "query_labmate.txt").read_text()


def test_readme_model_file_checks_clean(capsys):
    assert main(["check", str(ROOT / "examples" / "door.py")]) == 0
    assert "JAMMED is left only by reset" in capsys.readouterr().out


def test_readme_example_is_the_example_file():
    readme = (ROOT / "README.md").read_text()
    body = (ROOT / "examples" / "door.py").read_text().split('"""', 2)[2].strip()
    assert body in readme
