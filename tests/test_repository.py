"""Repository-level checks: lint is clean, README examples run, the CI runs the README command."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("args", [["check", "."], ["format", "--check", "."]])
def test_ruff_reports_nothing(args):
    result = subprocess.run(
        [sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr


def _code_blocks(path: Path, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", path.read_text(), re.S)


@pytest.mark.parametrize("document", ["README.md", "docs/envs.md"])
def test_documented_python_examples_run(document, monkeypatch):
    monkeypatch.chdir(ROOT)  # examples name files relative to the repository
    blocks = _code_blocks(ROOT / document, "python")
    assert blocks
    namespace: dict = {}
    for block in blocks:  # later blocks of a page may use names of earlier ones
        exec(compile(block, document, "exec"), namespace)


def test_readme_has_exactly_two_setup_commands_and_ci_runs_the_test_one():
    readme = (ROOT / "README.md").read_text()
    commands = _code_blocks(ROOT / "README.md", "bash")
    setup = [c for c in commands if "pip install" in c]
    assert len(setup) == 2, setup
    assert all(c.count("\n") == 1 for c in setup), "each set-up command is a single line"
    test_block = readme.split("<!-- test-command -->", 1)[1]
    assert "pytest" in test_block.split("```")[1]
    assert "README.md" in (ROOT / ".ci" / "run").read_text()
