"""Task configuration: defaults, YAML, overrides and validation naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from visco_gym.tasks import TASKS
from visco_gym.tasks.config import defaults, resolve, to_yaml
from visco_gym.tasks.preload import SCHEMA, PreloadTask

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(TASKS))
def test_committed_yaml_is_the_schema_default(name):
    path = ROOT / "configs" / "envs" / f"{name}.yaml"
    schema = TASKS[name].schema
    assert path.read_text() == to_yaml(schema, f"Default configuration of the {name} task.", name)
    assert resolve(schema, path) == resolve(schema)


def test_yaml_file_and_overrides_merge(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("object:\n  mass: [0.2, 0.3]\nreward:\n  time_cost: 0.05\n")
    cfg = resolve(SCHEMA, path, hold_time=2.0, **{"object.friction": [0.8, 0.9]})
    assert cfg["object"]["mass"] == (0.2, 0.3)
    assert cfg["object"]["friction"] == (0.8, 0.9)
    assert cfg["object"]["half_width"] == (0.02, 0.04)  # untouched default
    assert cfg["hold_time"] == (2.0, 2.0)  # a number is a fixed range
    assert cfg["reward"]["time_cost"] == 0.05
    assert PreloadTask(path).config == resolve(SCHEMA, path)


@pytest.mark.parametrize(
    ("overrides", "pattern"),
    [
        ({"colour": 1}, r"unknown config key 'colour'"),
        ({"object": {"volume": 1.0}}, r"unknown config key 'object.volume'"),
        (
            {"object.mass": "heavy"},
            r"'object.mass': expected a number or \[low, high\], got 'heavy'",
        ),
        ({"object": {"mass": [0.5, 0.1]}}, r"'object.mass': low must not exceed high"),
        (
            {"object": {"mass": [0.1, 200.0]}},
            r"'object.mass': must lie in \[0.001, 100\], got 200.0",
        ),
        ({"hold_time": -1.0}, r"'hold_time': must lie in \[0, 10000\], got -1.0"),
        ({"gamma": [0.0, 1.0]}, r"'gamma': must lie in \[0.001, 1000\], got 0.0"),
        ({"perturbation": {"directions": 2.5}}, r"'perturbation.directions': expected an integer"),
        ({"timing": {"fast_forward": "yes"}}, r"'timing.fast_forward': expected true or false"),
        ({"creep": "kelvin"}, r"'creep': must be one of \['exact', 'paper'\], got 'kelvin'"),
        (
            {"reward": {"metric_weights": [1.0, 2.0]}},
            r"'reward.metric_weights': expected a list of 3",
        ),
        ({"reward": 3}, r"'reward': expected a mapping"),
        ({"material": {"preset": "VHB 9999"}}, r"'material': preset must be one of"),
        ({"object": {"mass": float("nan")}}, r"'object.mass': must be finite, got nan"),
        ({"tolerance": {"translation": "1e-4"}}, r"'tolerance.translation'.*YAML 1\.1"),
        ({"object": {"curvature": [-20.0, 0.0]}}, r"'object.curvature': must lie in"),
    ],
)
def test_bad_config_names_the_key(overrides, pattern):
    with pytest.raises(ValueError, match=pattern):
        resolve(SCHEMA, None, **overrides)


def test_concave_tighter_than_pad_is_rejected():
    with pytest.raises(ValueError, match=r"'object.curvature': a concave side must be flatter"):
        PreloadTask(fingertip_radius=0.5, object={"curvature": [-5.0, 0.0]})


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ValueError, match=r"config file not found: 'nope.yaml'"):
        resolve(SCHEMA, "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("object: [1, 2\n")
    with pytest.raises(ValueError, match=r"is not valid YAML"):
        resolve(SCHEMA, bad)
    listy = tmp_path / "list.yaml"
    listy.write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match=r"must hold a mapping"):
        resolve(SCHEMA, listy)


def test_defaults_are_valid_and_documented():
    cfg = resolve(SCHEMA)
    assert cfg.keys() == defaults(SCHEMA).keys()
    text = to_yaml(SCHEMA, "t", "preload")
    assert yaml.safe_load(text) == defaults(SCHEMA) | {}


def test_counter_based_uniforms_agree_between_scalar_and_array():
    import numpy as np

    from visco_gym.tasks.rng import uniforms_array, uniforms_scalar

    seeds = np.array([0, 1, 12345, 2**62 + 7], dtype=np.uint64)
    episodes = np.array([0, 3, 99, 2**40], dtype=np.uint64)
    batch = uniforms_array(seeds, episodes, 9)
    for row, seed, episode in zip(batch, seeds, episodes, strict=True):
        assert row.tolist() == uniforms_scalar(int(seed), int(episode), 9)
    assert np.all((batch >= 0) & (batch < 1))
    assert len(np.unique(batch)) == batch.size
