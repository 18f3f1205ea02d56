"""Bad input is a ValueError naming the parameter and the value: never a NaN or a silent clamp."""

from __future__ import annotations

import numpy as np
import pytest

from visco_gym.model import (
    VHB4910,
    Material,
    contact_stiffness,
    effective_radius,
    grasp_metrics,
    hertz_radius,
    planar_grasp_stiffness,
)
from visco_gym.model.cases import single_finger, three_finger, two_finger

GOOD = {"e_inf": 4e4, "e_branches": (1e5, 5e4), "tau": (1.0, 10.0), "nu": 0.48}


@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("e_inf", 0.0, r"e_inf must be > 0, got 0\.0"),
        ("e_inf", -3.0, r"e_inf must be > 0, got -3\.0"),
        ("e_inf", np.nan, r"e_inf must be finite, got nan"),
        ("e_inf", np.inf, r"e_inf must be finite, got inf"),
        ("e_branches", (1e5, -1.0), r"e_branches must be > 0, got -1\.0 at index \(1,\)"),
        ("e_branches", (1e5, np.nan), r"e_branches must be finite, got nan at index \(1,\)"),
        ("tau", (0.0, 10.0), r"tau must be > 0, got 0\.0 at index \(0,\)"),
        ("tau", (1.0, np.inf), r"tau must be finite, got inf at index \(1,\)"),
        ("tau", (1.0,), r"equal length, got 2 moduli and 1 times"),
        ("nu", 0.5, r"nu must lie in the open interval \(0, 0\.5\), got 0\.5"),
        ("nu", 0.0, r"nu must lie in the open interval \(0, 0\.5\), got 0\.0"),
        ("nu", -0.2, r"got -0\.2"),
        ("nu", np.nan, r"nu must be finite, got nan"),
        ("e_inf", "1e5", r"e_inf must be a real number .* YAML"),
    ],
)
def test_bad_material(field, value, pattern):
    with pytest.raises(ValueError, match=pattern):
        Material(**{**GOOD, field: value})


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (lambda: Material.from_shear(-1.0, [1e4], [1.0], 0.4), r"s_inf must be > 0, got -1\.0"),
        (lambda: Material.elastic(0.0), r"e_inf must be > 0, got 0\.0"),
        (lambda: VHB4910.scaled(0.0), r"gamma must be > 0, got 0\.0"),
        (lambda: VHB4910.scaled(np.nan), r"gamma must be finite, got nan"),
        (lambda: VHB4910.kelvin_chain(eta0=-1e-6), r"eta0 must be > 0, got -1e-06"),
        (lambda: VHB4910.g(-1.0), r"t must be >= 0, got -1\.0"),
        (lambda: VHB4910.g([0.0, np.inf]), r"t must be finite, got inf at index \(1,\)"),
        (lambda: VHB4910.creep_compliance(np.nan), r"t must be finite, got nan"),
        (
            lambda: VHB4910.g(1.0, creep="Exact"),
            r"creep must be one of \('exact', 'paper'\), got 'Exact'",
        ),
        (lambda: VHB4910.creep_modulus(1.0, creep="kelvin"), r"got 'kelvin'"),
        (
            lambda: Material.from_dict({"preset": "VHB 4905"}),
            r"preset must be one of .* got 'VHB 4905'",
        ),
        (
            lambda: Material.from_dict({"elastic": 1e5, "colour": "red"}),
            r"unknown material key\(s\) \['colour'\]",
        ),
        (lambda: Material.from_dict({"nu": 0.4}), r"needs exactly one of"),
        (lambda: Material.from_dict({"elastic": "1e5"}), r"YAML"),
    ],
)
def test_bad_material_calls(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"f_n": 0.0}, r"f_n must be > 0, got 0\.0"),
        ({"f_n": -5.0}, r"f_n must be > 0, got -5\.0"),
        ({"f_n": np.array([5.0, np.nan])}, r"f_n must be finite, got nan at index \(1,\)"),
        ({"f_n": np.inf}, r"f_n must be finite, got inf"),
        ({"t_n": -0.1}, r"t_n must be >= 0, got -0\.1"),
        ({"t_t": -1.0}, r"t_t must be >= 0, got -1\.0"),
        ({"t_m": np.nan}, r"t_m must be finite, got nan"),
        ({"t_n": np.inf}, r"t_n must be finite, got inf"),
        ({"t_t": 3.0}, r"t_t must not exceed t_n .* got t_t=3\.0 > t_n=2\.0"),
        ({"t_m": 2.5}, r"t_m must not exceed t_n .* got t_m=2\.5 > t_n=2\.0"),
        ({"r_f": 0.0}, r"r_f must be > 0, got 0\.0"),
        ({"r_f": np.inf}, r"r_f must be finite, got inf"),
        ({"r_b": 0.0}, r"r_b must be non-zero"),
        ({"r_b": np.nan}, r"r_b must not be NaN, got nan"),
        ({"r_b": -0.05}, r"effective radius must be > 0.* got r_f=0\.1, r_b=-0\.05"),
        ({"r_b": -0.1}, r"effective radius must be > 0.* r_b=-0\.1"),
        ({"creep": "literal"}, r"creep must be one of .* got 'literal'"),
        ({"gamma": 0.0}, r"gamma must be > 0, got 0\.0"),
        ({"gamma": -2.0}, r"gamma must be > 0, got -2\.0"),
    ],
)
def test_bad_contact_input(kwargs, pattern):
    args = {"f_n": 5.0, "t_n": 2.0, "t_t": 1.0, "t_m": 1.0, **kwargs}
    with pytest.raises(ValueError, match=pattern):
        contact_stiffness(VHB4910, **args)


def test_bad_radius_helpers():
    with pytest.raises(ValueError, match=r"r_f must be > 0, got -0\.1"):
        effective_radius(-0.1)
    with pytest.raises(ValueError, match=r"f_n must be > 0, got 0\.0"):
        hertz_radius(VHB4910, 0.0)


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (
            lambda: two_finger(0.0, 1.0, loading="lifted"),
            r"loading must be one of \('loaded', 'normal'\), got 'lifted'",
        ),
        (lambda: three_finger(1.0, 1.0, loading=None), r"loading must be one of .* got None"),
        (lambda: single_finger(1.0, loading="tangential"), r"got 'tangential'"),
        (lambda: two_finger(np.nan, 1.0), r"offset must be finite, got nan"),
        (lambda: two_finger(0.0, 1.0, half_width=0.0), r"half_width must be > 0, got 0\.0"),
        (lambda: two_finger(0.0, -1.0), r"t must be >= 0, got -1\.0"),
        (lambda: two_finger(0.0, 1.0, f_n=0.0), r"f_n must be > 0, got 0\.0"),
        (lambda: two_finger(0.0, 1.0, preload=-1.0), r"preload must be >= 0, got -1\.0"),
        (lambda: two_finger(0.0, 1.0, creep="pape"), r"creep must be one of"),
        (lambda: two_finger(0.0, 1.0, materials=[VHB4910]), r"materials must list 2 materials"),
        (
            lambda: two_finger(0.0, 1.0, materials=[VHB4910, "VHB"]),
            r"materials\[1\] must be a Material",
        ),
        (lambda: three_finger(0.0, 1.0), r"theta must lie in \(0, pi\).* got 0\.0"),
        (lambda: three_finger(np.array([1.0, 4.0]), 1.0), r"got 4\.0 at index \(1,\)"),
        (lambda: three_finger(np.inf, 1.0), r"theta must be finite, got inf"),
        (lambda: three_finger(1.0, 1.0, radius=-0.04), r"radius must be > 0, got -0\.04"),
    ],
)
def test_bad_case_input(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


@pytest.mark.parametrize(
    ("k", "pattern"),
    [
        (np.eye(4), r"K must have shape \(\.\.\., 3, 3\) \(planar\) or \(\.\.\., 6, 6\)"),
        (np.array([[1.0, 2.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 1.0]]), r"K must be symmetric"),
        (np.diag([1.0, np.nan, 1.0]), r"K must be finite, got nan at index \(1, 1\)"),
        (np.diag([1.0, 1.0, np.inf]), r"K must be finite, got inf"),
        (np.zeros((3, 3)), r"G3 is undefined"),
    ],
)
def test_bad_stiffness_matrix(k, pattern):
    with pytest.raises(ValueError, match=pattern):
        grasp_metrics(k)


def test_bad_contacts_for_grasp_matrix():
    pos = np.array([[0.03, 0.0], [-0.03, 0.0]])
    nrm = np.array([[-1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match=r"normals must be unit vectors, got norm 2\.0"):
        planar_grasp_stiffness(pos, 2 * nrm, [1.0, 1.0], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"k_t must be >= 0, got -1\.0"):
        planar_grasp_stiffness(pos, nrm, [1.0, 1.0], [-1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"positions must have shape \(\.\.\., N, 2\)"):
        planar_grasp_stiffness(pos[:, :1], nrm, 1.0, 1.0, 1.0)
