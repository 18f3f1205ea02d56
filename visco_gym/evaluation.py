"""Playing policies on seeded tasks, and the references of the tactile tasks.

Every policy plays the same seeded tasks (seeds ``seed, seed + 1, ...``) in the same
environment, so comparisons are paired: the same drawn object, material, perturbation and
sensor noise for all. :func:`compare_references` is what ``visco-gym references`` reports: the
mean return with its 95 % confidence interval of the clairvoyant, blind and estimate-then-act
references and of every heuristic, the value of touch (clairvoyant minus blind, as a fraction
of the clairvoyant return) and the share of it that estimate-then-act recovers.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from scipy import stats

from .parallel import check_workers, map_jobs
from .policies import Policy
from .tasks.rng import check_seed

REFERENCE_SEED = 3_000_000  # held out from training (< 2e6) and from agent evaluations (2e6 +)
REFERENCES = ("clairvoyant", "blind", "estimate_then_act")


def play(env, policy: Policy, seeds, sequential: bool = False) -> list[dict]:
    """Play one episode per seed; per episode the return, outcome, actions, the record's keys.

    What is kept besides the return, survival and actions is the task record's: the last
    step's ``episode_keys`` and, step by step, its ``trace_keys``. ``sequential=True`` plays
    the tasks an environment seeded once meets instead: the first reset seeded with
    ``seeds[0]``, the next ones unseeded (the episodes 0, 1, ... of that seed's sequence, the
    tasks of a training evaluation, :class:`agents.train.SameTasksEvalCallback`).
    """
    base = env.unwrapped
    spec = base.task_spec
    episodes = []
    for k, seed in enumerate(seeds):
        reset_seed = None if sequential and k > 0 else int(seed)
        obs, info = env.reset(seed=reset_seed)
        policy.reset(base, obs, info)
        total, actions = 0.0, []
        traces: dict[str, list] = {name: [] for name in spec.trace_keys}
        while True:
            action = policy.act(obs)
            obs, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            actions.append(np.asarray(action, dtype=float).tolist())
            for name, key in spec.trace_keys.items():
                traces[name].append(float(info[key]))
            if terminated or truncated:
                break
        episode = {
            "seed": int(seed),
            "return": total,
            "survived": bool(info.get("survived", False)),
            "dropped": bool(info.get("dropped", False)),
            "actions": actions,
            **traces,
        }
        for key in spec.episode_keys:
            if key in info:
                episode[key] = float(info[key])
        if "expected_success" in info:  # the realized success replaced by its expectation
            episode["expected_return"] = (
                total - float(info["success"]) + float(info["expected_success"])
            )
        episodes.append(episode)
    return episodes


def mean_ci(values, confidence: float = 0.95) -> tuple[float, float]:
    """Mean and the half-width of its t confidence interval."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float(x.mean()), math.inf
    half = stats.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
    return float(x.mean()), float(half)


def paired_margin(results: dict, a: str, b: str) -> tuple[float, float]:
    """Mean of ``return(a) - return(b)`` over the shared tasks, and its 95 % CI half-width."""
    diff = [x["return"] - y["return"] for x, y in zip(results[a], results[b], strict=True)]
    return mean_ci(diff)


def _reference_policies(env) -> dict:
    """Return a task's reference policies and heuristics by name (its record's parts)."""
    spec, task = env.unwrapped.task_spec, env.unwrapped.task
    policies = dict(spec.part("references")(task))
    for heuristic in spec.part("baselines")(task, 0):
        policies[heuristic.name] = heuristic
    return policies


def _play_chunk(job) -> dict:
    """Play the named policies of a task on a chunk of seeds (one worker's share)."""
    env_id, config, seeds, names = job
    env = gym.make(env_id, **config)
    policies = _reference_policies(env)
    chosen = policies if names is None else {name: policies[name] for name in names}
    out = {name: play(env, policy, seeds) for name, policy in chosen.items()}
    env.close()
    return out


def play_references(
    env_id: str,
    seeds,
    config: dict | None = None,
    names=None,
    workers: int = 1,
    progress=None,
    address: str | None = None,
) -> dict[str, list[dict]]:
    """Play a task's references and heuristics (or those ``names``) on seeded tasks.

    Returns ``{name: episodes}`` (:func:`play`'s records), the same whatever ``workers`` and
    ``address`` (:func:`play_in_chunks`).
    """
    from .registration import spec_of

    spec = spec_of(env_id)
    if spec.references is None:
        raise ValueError(
            f"--env: {env_id} has no clairvoyant and blind references (the tactile tasks do)"
        )
    check_workers(workers)
    config = dict(config or {})
    env = gym.make(env_id, **config)  # a bad config fails here, in this process
    known = list(_reference_policies(env))
    env.close()
    unknown = [name for name in (names or ()) if name not in known]
    if unknown:
        raise ValueError(f"unknown policies {unknown}; {env_id} has {known}")
    return play_in_chunks(
        _play_chunk,
        lambda chunk: (env_id, config, chunk, names),
        seeds,
        workers,
        progress,
        address,
    )


def play_in_chunks(
    play_chunk, job, seeds, workers: int = 1, progress=None, address: str | None = None
) -> dict:
    """Play seeded tasks in chunks, in this process or shared by ``workers`` workers.

    ``play_chunk(job(chunk))`` plays the tasks of one chunk of seeds and returns ``{name:
    episodes}``; ``play_chunk`` is a module-level function and ``job(chunk)`` a tuple, so that
    both pickle to a worker (:func:`visco_gym.parallel.map_jobs`: Ray workers, on the cluster
    at ``address`` if given, else local processes). Chunks of at most 25 tasks, four or more
    per worker, keep the workers busy to the end. The episodes of every name are joined in the
    seeds' order: the result does not depend on ``workers`` or on where they ran.
    ``progress(done, total)`` after each chunk.
    """
    seeds = [int(s) for s in seeds]
    size = max(1, min(25, math.ceil(len(seeds) / (4 * workers))))
    jobs = [job(seeds[i : i + size]) for i in range(0, len(seeds), size)]
    done = [0]

    def collect(part):
        done[0] += len(next(iter(part.values())))
        if progress is not None:
            progress(done[0], len(seeds))

    parts = map_jobs(play_chunk, jobs, workers, address, collect)
    return {name: [e for part in parts for e in part[name]] for name in parts[0]}


def compare_references(
    env_id: str,
    episodes: int = 500,
    seed: int = REFERENCE_SEED,
    config: dict | None = None,
    workers: int = 1,
    progress=None,
    address: str | None = None,
) -> dict:
    """Play the references and heuristics of a task on the same seeded tasks; summarize.

    Parameters
    ----------
    env_id : str
        A registered id whose record names ``references`` (the tactile tasks).
    episodes : int
        Seeded tasks, seeds ``seed .. seed + episodes - 1``; at least 2.
    seed : int
        The first task's seed.
    config : dict, optional
        Config overrides of the environment (e.g. the sensor's noise).
    workers : int
        Workers sharing the tasks (the result does not depend on it): Ray's if installed,
        else local processes (:func:`visco_gym.parallel.map_jobs`).
    progress : callable, optional
        ``progress(done, total)`` after each chunk of tasks.
    address : str, optional
        A Ray cluster's address: the tasks are played there.

    Returns
    -------
    dict
        ``clairvoyant``, ``blind``, ``estimate_then_act`` (mean returns), ``heuristics``
        (name -> mean return), ``ci95`` (name -> half-width of the 95 % CI of the mean),
        ``value_of_touch`` (``(clairvoyant - blind) / clairvoyant``) and its paired CI,
        ``estimate_then_act_recovered`` (``(estimate_then_act - blind) / (clairvoyant -
        blind)``), ``below_clairvoyant`` (name -> ``1 - mean / clairvoyant``) and the episodes.
    """
    if not (isinstance(episodes, int) and episodes >= 2):
        raise ValueError(f"--episodes must be an integer >= 2, got {episodes!r}")
    seed = check_seed(seed, episodes, "--seed")
    seeds = range(seed, seed + episodes)
    results = play_references(env_id, seeds, config, None, workers, progress, address)
    return summarize_references(env_id, results, seed)


def summarize_references(env_id: str, results: dict, seed: int) -> dict:
    """Return the summary of :func:`compare_references` from the played episodes.

    Where every episode carries an ``expected_return`` (the task reports the expectation of
    its success over the draws that follow the last decision, ``info["expected_success"]``),
    ``expected`` holds the same figures for it: the same comparison with the outcome's
    variance removed.
    """
    returns = {name: np.array([e["return"] for e in eps]) for name, eps in results.items()}
    first = next(iter(results.values()))
    summary = {
        "env": env_id,
        "episodes": len(first),
        "seeds": [seed, seed + len(first) - 1],
        **_figures(returns, [name for name in results if name not in REFERENCES]),
    }
    if all("expected_return" in e for eps in results.values() for e in eps):
        expected = {
            name: np.array([e["expected_return"] for e in eps]) for name, eps in results.items()
        }
        summary["expected"] = _figures(expected, list(summary["heuristics"]))
    summary["episodes_detail"] = results
    return summary


def _figures(returns: dict, heuristics: list) -> dict:
    """Means, CIs, the value of touch and every margin below the clairvoyant of some returns."""
    means, halves = {}, {}
    for name, values in returns.items():
        means[name], halves[name] = mean_ci(values)
    clair, blind = means["clairvoyant"], means["blind"]
    touch, touch_half = mean_ci(returns["clairvoyant"] - returns["blind"])
    others = [name for name in returns if name != "clairvoyant"]
    return {
        **{name: means[name] for name in REFERENCES},
        "heuristics": {name: means[name] for name in heuristics},
        "ci95": halves,
        "value_of_touch": touch / clair if clair != 0 else math.nan,
        "value_of_touch_ci95": touch_half / abs(clair) if clair != 0 else math.nan,
        "estimate_then_act_recovered": (means["estimate_then_act"] - blind) / (clair - blind)
        if clair != blind
        else math.nan,
        "below_clairvoyant": {
            name: 1.0 - means[name] / clair if clair != 0 else math.nan for name in others
        },
        # the paired CI of each margin (the same tasks, the same draws), over the clairvoyant
        "below_clairvoyant_ci95": {
            name: mean_ci(returns["clairvoyant"] - returns[name])[1] / abs(clair)
            if clair != 0
            else math.nan
            for name in others
        },
    }


def references_table(summary: dict) -> str:
    """Return a Markdown table of a :func:`compare_references` summary."""
    lines = [
        f"{summary['env']}: {summary['episodes']} seeded tasks (seeds {summary['seeds'][0]}"
        f"..{summary['seeds'][1]})",
    ]
    blocks = [("mean return", summary)]
    if "expected" in summary:
        blocks.append(("expected return (the outcome's draw averaged out)", summary["expected"]))
    for title, figures in blocks:
        lines += [
            "",
            f"| policy | {title} | 95 % CI | below clairvoyant (paired 95 % CI) |",
            "|---|---|---|---|",
        ]
        rows = [(name, figures[name]) for name in REFERENCES]
        rows += list(figures["heuristics"].items())
        for name, mean in rows:
            below = figures["below_clairvoyant"].get(name, 0.0)
            margin = figures.get("below_clairvoyant_ci95", {}).get(name)
            margin = "" if margin is None else f" (±{100 * margin:.1f} %)"
            half = figures["ci95"][name]
            lines.append(f"| {name} | {mean:.4f} | ±{half:.4f} | {100 * below:.1f} %{margin} |")
        lines += [
            "",
            f"value of touch: {100 * figures['value_of_touch']:.1f} % of the clairvoyant return "
            f"(±{100 * figures['value_of_touch_ci95']:.1f} %); estimate-then-act recovers "
            f"{100 * figures['estimate_then_act_recovered']:.1f} % of it",
        ]
    return "\n".join(lines) + "\n"
