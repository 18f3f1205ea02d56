"""The figure regeneration: every figure renders, and its CSV holds the model's numbers."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from visco_gym import cli, figures
from visco_gym.model import VHB4910


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.parametrize("creep", ["exact", "paper"])
def test_every_figure_renders_png_and_csv(tmp_path, creep):
    paths = figures.write_all(tmp_path, creep)
    pngs = sorted(p.name for p in paths if p.suffix == ".png")
    assert pngs == sorted(f"{k}.png" for k in figures.FIGURES)
    for p in paths:
        assert p.stat().st_size > 1000
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = _rows(tmp_path / "fig02.csv")
    at_10 = [r for r in rows if r["series"] == "gamma = 1" and float(r["t_s"]) == 10.0]
    assert float(at_10[0]["y"]) == pytest.approx(float(VHB4910.g(10.0, creep)), rel=1e-9)


def test_figure_data_shows_the_papers_findings():
    # Fig. 9: every metric peaks at the symmetric grasp, 60 degrees
    for panel in figures.fig09a().panels:
        for x, y in panel.series.values():
            assert x[np.argmax(y)] == pytest.approx(60.0, abs=0.5)
    # Fig. 10(b): with the viscosity mismatch the optimum starts at 60 deg and then leaves it
    g2 = figures.fig10b().panels[1]
    for _, best in g2.series.values():
        assert best[0] == pytest.approx(60.0, abs=1e-3)
        assert abs(best[-1] - 60.0) > 2.0


def test_optimal_theta_is_a_maximum():
    th = figures.optimal_theta(2.0, metric=1)
    from visco_gym.model.cases import three_finger

    mats = figures._mismatch_materials(1.0, "exact")
    best = three_finger(th, 2.0, materials=mats)[1]
    around = three_finger(np.array([th - 1e-3, th + 1e-3]), 2.0, materials=mats)[1]
    assert np.all(around < best)


def test_unknown_figure_is_an_error(tmp_path):
    with pytest.raises(ValueError, match=r"unknown figure\(s\) \['fig99'\]"):
        figures.write_all(tmp_path, only=["fig99"])


def test_cli_figures_only(tmp_path, capsys):
    assert cli.main(["figures", "--out", str(tmp_path), "--only", "fig02", "fig05"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "fig02.csv",
        "fig02.png",
        "fig05.csv",
        "fig05.png",
    ]
    assert "2 figures" in capsys.readouterr().out


def test_cli_metrics_json_matches_library(capsys):
    from visco_gym.model.cases import two_finger

    cli.main(["metrics", "two-finger", "--offset", "0", "0.02", "--time", "3", "--force", "7"])
    out = json.loads(capsys.readouterr().out)
    expected = two_finger(np.array([0.0, 0.02]), 3.0, 7.0)
    for name, values in zip(("G1", "G2", "G3"), expected, strict=True):
        assert np.allclose(out[name], values, rtol=1e-12)


def test_cli_metrics_is_strict_json(capsys):
    cli.main(["metrics", "single", "--time", "0", "2"])
    text = capsys.readouterr().out
    out = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert out["inputs"]["r_b"] == "inf"
    assert len(out["K_n_N_per_m"]) == 2


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["metrics", "two-finger"], "--offset is required"),
        (["metrics", "three-finger", "--theta", "4"], "theta must lie in (0, pi)"),
        (["metrics", "single", "--force", "-1"], "f_n must be > 0, got -1.0"),
        (["metrics", "single", "--time", "nan"], "t must be finite, got nan"),
        (["metrics", "single", "--material", "missing.yaml"], "no such file 'missing.yaml'"),
        (["metrics", "single", "--time", "soon"], "not a number: 'soon'"),
    ],
)
def test_cli_bad_input_exits_2_with_message(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
