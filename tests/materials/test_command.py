"""``visco-gym fit-material``: a messy machine file to a material every environment runs."""

from __future__ import annotations

import json
import re

import gymnasium as gym
import numpy as np
import pytest
import yaml

import visco_gym
from tests.materials import synthetic
from visco_gym import cli
from visco_gym.materials import relaxation_modulus
from visco_gym.model import Material

L0, A0 = 0.08, 22e-6  # m, m^2: the VHB 4910 test's geometry
TRUE = (13.7e3, [56.4e3, 31.5e3, 19.8e3], [0.82, 10.7, 500.0])  # Hossain's VHB 4910 (Pa, s)


def machine_file(path, duration=1800.0):
    """A relaxation test of TRUE as a Chinese test machine writes it: GBK header, units row,
    quoted numbers, CRLF, a blank line, timestamps written twice after the ramp."""
    t, stretch, stress, _ = synthetic.relaxation_test(*TRUE, duration=duration)
    displacement_mm = (stretch - 1.0) * L0 * 1e3
    force = stress * A0
    lines = ["时间,位移,力", "(s),(mm),(N)"]
    for i, (ti, di, fi) in enumerate(zip(t, displacement_mm, force, strict=True)):
        lines.append(f'"{ti:.4f}","{di:.6f}","{fi:.7f}"')
        if i in (130, 131, 400):  # the controller logged the tick twice
            lines.append(f'"{ti:.4f}","{di:.6f}","{fi:.7f}"')
        if i == 1000:
            lines.append("")
    path.write_bytes("\r\n".join(lines).encode("gbk"))
    return path


ARGS = ["--columns", "时间,位移,力", "--units", "s,mm,N", "--length", str(L0), "--area", str(A0)]


def test_fit_material_writes_a_material_every_environment_runs(tmp_path, capsys):
    """The JSON names the errors and branches; the YAML is the fitted G(t) (within 1 % of
    the true one) with its provenance; the plot is written; and all eight ids run with the
    file as their material, in the analytic twins and in PyBullet."""
    data = machine_file(tmp_path / "test.csv")
    out, plot = tmp_path / "fitted.yaml", tmp_path / "fit.png"
    argv = ["fit-material", str(data), "--test", "relaxation", *ARGS, "--out", str(out)]
    assert cli.main([*argv, "--plot", str(plot), "--json", "--bootstrap", "5"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["rms_relative_error"] < 0.01 and summary["branches"] == 3
    assert summary["rms_relative_error_after_fit_window"] is None
    spec = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert spec == summary["material"] and spec["provenance"]["stretch"] == 1.5
    assert spec["provenance"]["source"] == "test.csv" and len(spec["provenance"]["s_std"]) == 3
    material = Material.from_dict(spec)
    times = np.geomspace(0.02, 1800.0, 300)
    fitted = material.shear(material.relaxation_modulus(times))
    assert np.max(np.abs(fitted / relaxation_modulus(*TRUE, times) - 1)) < 0.01
    assert plot.stat().st_size > 10_000
    for env_id in sorted(i for spec_ in visco_gym.BUILTIN for i in spec_.env_ids):
        env = gym.make(env_id, material=str(out))
        env.reset(seed=0)
        *_, info = env.step(env.action_space.sample())
        assert np.isfinite(info["reward"]), env_id
        assert env.unwrapped.task.material == material
        env.close()


def test_fit_until_reports_the_prediction_of_the_rest(tmp_path, capsys):
    data = machine_file(tmp_path / "test.csv")
    out = tmp_path / "fitted.yaml"
    argv = ["fit-material", str(data), "--test", "relaxation", *ARGS, "--out", str(out)]
    assert cli.main([*argv, "--fit-until", "600", "--json", "--bootstrap", "0"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert 0 < summary["rms_relative_error_after_fit_window"] < 0.01
    assert summary["material"]["provenance"]["fit_until_s"] == 600.0


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--length", "0"], "length must be a finite number > 0"),
        (["--nu", "0.5"], r"nu must lie in \(0, 0.5\)"),
        (["--units", "s,mm,lbf"], "unit of force must be one of"),
        (["--columns", "time,位移,力"], "no column named 'time'"),
        (["--fit-until", "5000"], "fit_until must lie within the data"),
    ],
)
def test_bad_options_exit_2_and_write_nothing(tmp_path, capsys, extra, message):
    data = machine_file(tmp_path / "test.csv", duration=60.0)
    out = tmp_path / "fitted.yaml"
    argv = ["fit-material", str(data), "--test", "relaxation", *ARGS, "--out", str(out), *extra]
    with pytest.raises(SystemExit) as exit_:
        cli.main(argv)
    assert exit_.value.code == 2 and not out.exists()
    err = capsys.readouterr().err
    assert re.search(message, err), err


def test_a_malformed_file_names_its_row_and_column(tmp_path, capsys):
    data = machine_file(tmp_path / "test.csv", duration=60.0)
    text = data.read_bytes().decode("gbk").replace('"1.0000",', '"1.0O00",', 1)
    data.write_bytes(text.encode("gbk"))
    out = tmp_path / "fitted.yaml"
    argv = ["fit-material", str(data), "--test", "relaxation", *ARGS, "--out", str(out)]
    with pytest.raises(SystemExit):
        cli.main(argv)
    err = capsys.readouterr().err
    assert "row 53, column 1 (time): '1.0O00' is not a finite number" in err and not out.exists()
