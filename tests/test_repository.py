"""Repository-level checks: lint is clean, README examples run, the CI runs the README command."""

from __future__ import annotations

import importlib.util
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


@pytest.mark.parametrize("document", ["README.md", "docs/envs.md", "docs/materials.md"])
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


def test_the_readme_gifs_exist_load_and_are_small():
    """Every GIF the README shows is in the repository, an animation of 640 x 480 frames and
    more (the camera's, the panel beside it) that loads, under 2 MB; one per task, each made by
    the demo command the README gives next to them."""
    from PIL import Image

    readme = (ROOT / "README.md").read_text()
    gifs = re.findall(r"!\[[^\]]*\]\(([^)]+\.gif)\)", readme)
    tasks = ("preload", "regrasp", "tactile_preload", "tactile_regrasp")
    assert sorted(Path(g).stem for g in gifs) == sorted(tasks)
    for gif in gifs:
        path = ROOT / gif
        assert path.stat().st_size < 2_000_000, gif
        with Image.open(path) as image:
            assert image.format == "GIF" and image.n_frames >= 5, gif
            assert image.size[0] >= 640 and image.size[1] == 480, (gif, image.size)
            image.seek(image.n_frames - 1)
            image.convert("RGB")  # every frame decodes
        command = f"--out {gif}"
        assert command in readme, f"no demo command in the README writes {gif}"


def test_every_deliberate_bug_of_the_mutation_check_still_applies(monkeypatch):
    """Each mutation of ``benchmarks/mutations.py`` replaces code that occurs exactly once in
    its file, and the tests it names exist: a refactor that moves the code makes the
    mutation stale, and the check would then stop at it (as it did once, unnoticed)."""
    spec = importlib.util.spec_from_file_location("mutations", ROOT / "benchmarks/mutations.py")
    mutations = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "mutations", mutations)  # its dataclass looks itself up
    spec.loader.exec_module(mutations)
    assert len(mutations.MUTATIONS) >= 20
    for mutation in mutations.MUTATIONS:
        text = (ROOT / mutation.path).read_text()
        assert text.count(mutation.old) == 1, mutation.name
        assert mutation.old != mutation.new, mutation.name
        for test in mutation.tests:
            path, _, name = test.partition("::")
            assert (ROOT / path).is_file(), (mutation.name, test)
            if name:
                assert f"def {name}(" in (ROOT / path).read_text(), (mutation.name, test)
