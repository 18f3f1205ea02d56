"""A task's ``material`` as a list: one drawn per episode, reproducible, the physics its own."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import visco_gym
from visco_gym.model import Material

SILICONE = "configs/materials/soft_silicone_example.yaml"
MEASURED = "configs/materials/vhb4910_measured.yaml"
# a third pad: the example silicone's moduli with the others' Poisson's ratio (Regrasp's elastic
# fingertips 2-3 take the nominal material's, so a list's pads share it here to compare)
SOFT = {"name": "soft", "nu": 0.48, "e_inf": 60e3, "e": [90e3, 30e3], "tau": [0.3, 8.0]}
MATERIALS = [{"preset": "VHB 4910"}, {"material": MEASURED, "weight": 2.0}, SOFT]
WEIGHTS = np.array([1.0, 2.0, 1.0]) / 4.0
ANALYTIC = sorted(spec.analytic_id for spec in visco_gym.BUILTIN)
SIMULATED = sorted(spec.simulated_id for spec in visco_gym.BUILTIN if spec.simulated_id)


def _episodes(env, seed: int, count: int, steps: int = 3) -> list:
    """``(material index, trace)`` of ``count`` episodes under fixed actions; the trace holds
    the first observation, then each step's observation, reward and physical ``info``."""
    out = []
    obs, info = env.reset(seed=seed)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *env.action_space.shape))
    for _ in range(count):
        index = info["task"].get("material_index")
        trace = [obs]
        for a in actions.astype(np.float32):
            obs, reward, terminated, truncated, step_info = env.step(a)
            trace.append((obs, reward, step_info))
            if terminated or truncated:
                break
        out.append((index, trace))
        obs, info = env.reset()
    return out


# What depends on the task's nominal (first) material rather than the episode's: the metric
# term's normalization by the reference grasp, and the readings' full scale in observations.
NOMINAL = {"metric", "reward"}


def _same(a, b, physical_only: bool = False) -> bool:
    """Whether two lists of episodes are equal bitwise: observations, rewards and ``info``
    (``physical_only``: only the ``info`` values that do not depend on the nominal material)."""

    def flat(episodes):
        out = []
        for _, trace in episodes:
            out += [] if physical_only else [trace[0]]
            for obs, reward, info in trace[1:]:
                out += [] if physical_only else [obs, np.float64(reward)]
                out += [np.asarray(info[k]) for k in sorted(info) if k not in NOMINAL]
        return out

    fa, fb = flat(a), flat(b)
    return len(fa) == len(fb) and all(np.array_equal(x, y) for x, y in zip(fa, fb, strict=True))


@pytest.mark.parametrize("env_id", ANALYTIC)
def test_the_draws_follow_the_weights_and_reproduce_under_the_seed(env_id):
    """4,000 episodes: each material's share within 4 standard errors of its weight; the same
    seed gives the same materials and the same episodes bitwise, another seed others; the
    native vector environment draws what single environments seeded s, s + 1, ... draw."""
    env = gym.make(env_id, material=MATERIALS)
    env.reset(seed=11)
    counts = np.zeros(3)
    for _ in range(4000):
        _, info = env.reset()
        counts[int(info["task"]["material_index"])] += 1
    share = counts / 4000
    assert np.all(np.abs(share - WEIGHTS) < 4 * np.sqrt(WEIGHTS * (1 - WEIGHTS) / 4000)), share
    a = _episodes(gym.make(env_id, material=MATERIALS), 5, 12)
    b = _episodes(gym.make(env_id, material=MATERIALS), 5, 12)
    c = _episodes(gym.make(env_id, material=MATERIALS), 6, 12)
    assert [i for i, _ in a] == [i for i, _ in b] and _same(a, b)
    assert [i for i, _ in a] != [i for i, _ in c]
    vector = gym.make_vec(
        env_id, num_envs=16, vectorization_mode="vector_entry_point", material=MATERIALS
    )
    _, infos = vector.reset(seed=40)
    singles = [
        gym.make(env_id, material=MATERIALS).reset(seed=40 + i)[1]["task"]["material_index"]
        for i in range(16)
    ]
    assert np.array_equal(infos["task"]["material_index"], singles)


@pytest.mark.parametrize("env_id", ANALYTIC + SIMULATED)
def test_an_episode_of_a_drawn_material_is_that_materials_episode(env_id):
    """The material is drawn from a uniform of its own (the last): every other draw of the
    episode is unchanged, so an episode that drew material k plays bitwise as the episode of
    the same seed in an environment of material k alone (analytic twins and PyBullet): every
    physical value of ``info`` (metrics, survival, readings, sag, ...); only the metric term's
    normalization (the reference grasp) and the readings' full scale are the nominal
    material's."""
    count = 3 if env_id in SIMULATED else 10
    listed = _episodes(gym.make(env_id, material=MATERIALS), 22, count, steps=2)
    drawn = {int(i) for i, _ in listed}
    assert len(drawn) >= 2, drawn  # more than one material among the episodes
    for k, entry in enumerate(MATERIALS):
        alone = entry["material"] if isinstance(entry, dict) and "material" in entry else entry
        single = _episodes(gym.make(env_id, material=alone), 22, count, steps=2)
        for (index, trace), (_, own) in zip(listed, single, strict=True):
            if int(index) == k:
                assert _same([(k, trace)], [(k, own)], physical_only=True), (env_id, k)


def test_the_tasks_material_is_the_lists_first_and_scales_cover_every_material():
    env = gym.make("visco_gym/TactilePreloadAnalytic-v0", material=MATERIALS)
    task = env.unwrapped.task
    assert task.material == Material.from_dict({"preset": "VHB 4910"})
    assert len(task.materials) == 3 and task.random_slots == type(task).random_slots + 1
    for m in task.materials:  # the sensor's full scale holds every material's readings
        one = gym.make("visco_gym/TactilePreloadAnalytic-v0", material=m.to_dict()).unwrapped
        for key, value in one.task.scales.items():
            assert task.scales[key] >= value


@pytest.mark.parametrize("env_id", sorted(i for i in ANALYTIC if "Tactile" in i))
def test_the_tactile_references_refuse_a_list(env_id):
    """The blind optimum and the estimate marginalize over the task's family around one
    nominal material: with a list they would leave it out, so they say so."""
    env = gym.make(env_id, material=MATERIALS)
    obs, info = env.reset(seed=0)
    blind = env.unwrapped.task_spec.part("references")(env.unwrapped.task)["blind"]
    with pytest.raises(ValueError, match="the blind optimum assumes one nominal material"):
        blind.reset(env.unwrapped, obs, info)
        blind.act(obs)


@pytest.mark.parametrize(
    "material, message",
    [
        ([], r"'material': a list of materials must not be empty"),
        ([{"material": SILICONE, "weight": 0}], r"'material\[0\].weight': expected a number > 0"),
        ([SILICONE, {"material": SILICONE, "share": 1}], r"'material\[1\]': unknown key"),
        ([SILICONE, {"preset": "nope"}], r"'material\[1\]': preset must be one of"),
        ([SILICONE, "configs/materials/missing.yaml"], r"'material\[1\]': cannot read"),
        ("configs/materials/README.md", "a material file must be .yaml"),
    ],
)
def test_bad_material_lists_are_value_errors_naming_the_entry(material, message):
    with pytest.raises(ValueError, match=message):
        gym.make("visco_gym/PreloadAnalytic-v0", material=material)
