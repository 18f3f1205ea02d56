"""The ``visco-gym`` command line: figures, metrics, config, demo, train, evaluate, references.

Errors in what the user typed end with a one-line message and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .model import CREEP_DEFINITIONS, VHB4910, Material, instantaneous_elastic
from .model.cases import LOADINGS, single_finger, three_finger, two_finger


def _load_material(spec: str | None) -> Material:
    """Return a material from a YAML file path, or VHB 4910 by default."""
    if spec is None:
        return VHB4910
    import yaml

    path = Path(spec)
    if not path.is_file():
        raise ValueError(f"--material: no such file {spec!r}")
    return Material.from_dict(yaml.safe_load(path.read_text()))


def _figures(args) -> int:
    from . import figures

    start = time.perf_counter()

    def progress(name):
        print(f"  {name}", file=sys.stderr, flush=True)

    print(f"writing figures ({args.creep} creep) to {args.out}", file=sys.stderr)
    paths = figures.write_all(args.out, args.creep, args.only, progress)
    pngs = [p for p in paths if p.suffix == ".png"]
    elapsed = time.perf_counter() - start
    print(f"{len(pngs)} figures, {len(paths) - len(pngs)} CSV files in {elapsed:.1f} s")
    return 0


def _value(values: list[float] | None):
    """One number stays a number, several become an array (they broadcast)."""
    if values is None:
        return None
    return values[0] if len(values) == 1 else np.array(values)


def _plain(x):
    """JSON-ready numbers; infinities become the strings "inf"/"-inf" (JSON has no inf)."""
    x = np.asarray(x, dtype=float)
    if x.ndim:
        return [_plain(v) for v in x]
    return float(x) if np.isfinite(x) else str(float(x))


def _metrics(args) -> int:
    material = _load_material(args.material)
    t, f_n = _value(args.time), _value(args.force)
    common = {
        "loading": args.loading,
        "creep": args.creep,
        "preload": _value(args.preload),
        "gamma": _value(args.gamma),
        "r_f": args.r_f,
    }
    inputs = {"t_s": t, "f_n_N": f_n, **common}
    if args.case == "single":
        values = single_finger(t, f_n, material=material, r_b=args.r_b, **common)
        names = ("K_n_N_per_m", "K_t_N_per_m", "K_m_Nm_per_rad")
        inputs["r_b"] = args.r_b
    elif args.case == "two-finger":
        if args.offset is None:
            raise ValueError("--offset is required for the two-finger case")
        offset = _value(args.offset)
        values = two_finger(
            offset, t, f_n, half_width=args.half_width, materials=[material] * 2, **common
        )
        names = ("G1", "G2", "G3")
        inputs.update(offset_m=offset, half_width_m=args.half_width)
    else:
        if args.theta is None:
            raise ValueError("--theta is required for the three-finger case")
        theta = _value(args.theta)
        mats = [material] * 3
        if args.mismatch:
            elastic = instantaneous_elastic(material, args.creep)
            mats = [material, elastic, elastic]
        values = three_finger(theta, t, f_n, radius=args.radius, materials=mats, **common)
        names = ("G1", "G2", "G3")
        inputs.update(theta_rad=theta, radius_m=args.radius, mismatch=args.mismatch)

    out = {
        "case": args.case,
        "material": material.name,
        "inputs": {k: _plain(v) if not isinstance(v, str | bool) else v for k, v in inputs.items()},
    }
    out.update({name: _plain(v) for name, v in zip(names, values, strict=True)})
    print(json.dumps(out, indent=2 if args.pretty else None))
    return 0


def _config(args) -> int:
    from .registration import TASKS
    from .tasks.config import to_yaml

    task = TASKS[args.task].task_class
    sys.stdout.write(
        to_yaml(task.schema, f"Default configuration of the {args.task} task.", args.task)
    )
    return 0


def _demo(args) -> int:
    from .demo import run_demo

    def progress(steps, frames):
        print(f"\r  step {steps}, {frames} frames", end="", file=sys.stderr, flush=True)

    print(f"filming {args.env} (seed {args.seed}) to {args.out}", file=sys.stderr)
    summary = run_demo(
        args.env,
        args.out,
        seed=args.seed,
        action=args.action,
        interval=args.interval,
        fps=args.fps,
        progress=progress,
        policy=args.policy,
        full_stepping=args.full_stepping,
    )
    print(file=sys.stderr)
    summary.pop("panel")  # every physics step's sag and stiffness: the GIF draws them
    print(json.dumps(summary))
    return 0


def _fit_material(args) -> int:
    from .materials import command

    summary = command.run(args)
    if args.json:
        print(json.dumps(summary))
    else:
        print(
            f"{summary['test']} fit of {summary['path']}: {summary['branches']} branches "
            f"({summary['chosen']}), RMS relative error over the hold "
            f"{100 * summary['rms_relative_error']:.2f} %; wrote {summary['out']}"
        )
    return 0


def _train(args) -> int:
    # The agents package builds on visco_gym (never the reverse): imported only here.
    from agents import config as agent_config
    from agents.train import check, train

    overrides = {}
    if args.env is not None:
        overrides["env"] = args.env
    if args.timesteps is not None:
        overrides["timesteps"] = args.timesteps
    cfg = agent_config.load(args.config, **overrides)
    seeds = cfg["seeds"] if args.seed is None else [args.seed]
    check(cfg, seeds[0])  # a bad config stops here, before any training
    out = args.out or Path("runs") / Path(args.config).stem
    for seed in seeds:
        print(f"training {cfg['algorithm']} on {cfg['env']}, seed {seed}", file=sys.stderr)
        metrics = train(
            cfg,
            out,
            seed,
            resume=args.resume,
            progress_bar=not args.quiet,
            overwrite=args.overwrite,
        )
        last = metrics["evaluations"][-1]["mean_reward"] if metrics["evaluations"] else None
        print(
            json.dumps(
                {
                    "run": str(Path(out) / f"seed_{seed}"),
                    "final_eval": last,
                    "timesteps": metrics["timesteps"],
                    "wall_time_s": round(metrics["wall_time_s"], 1),
                }
            )
        )
    return 0


def _evaluate(args) -> int:
    from agents.evaluate import evaluate

    def progress(name):
        print(f"  {name}", file=sys.stderr, flush=True)

    print(f"evaluating {args.run_dir} on {args.episodes} tasks", file=sys.stderr)
    report = evaluate(
        args.run_dir,
        args.env,
        args.episodes,
        args.out,
        progress=progress,
        workers=args.workers,
        address=args.address,
    )
    print((Path(report["out"]) / "report.md").read_text())
    return 0


def _sweep(args) -> int:
    from agents.sweep import run

    print(f"sweeping {args.config}", file=sys.stderr)
    summary = run(
        args.config,
        out=args.out,
        address=args.address,
        trials=args.trials,
        timesteps=args.timesteps,
        resume=args.resume,
    )
    counts: dict = {}
    for row in summary["trials"]:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
        if row["status"] == "failed":
            print(f"  {row['trial']} failed: {row['error']}", file=sys.stderr)
    print(json.dumps({"out": summary["out"], "trials": counts, "best": summary["best"]}))
    if summary["unfinished"]:  # interrupted (Ctrl-C): Tune saved the experiment's state
        print(
            f"interrupted with {summary['unfinished']} trials to run; continue with: visco-gym "
            f"sweep --config {args.config} --out {summary['out']} --resume",
            file=sys.stderr,
        )
        return 130
    return 0


def _references(args) -> int:
    from .evaluation import compare_references, references_table

    def progress(done, total):
        print(f"\r  {done}/{total} tasks", end="", file=sys.stderr, flush=True)

    print(f"playing the references of {args.env} on {args.episodes} tasks", file=sys.stderr)
    summary = compare_references(
        args.env,
        args.episodes,
        args.seed,
        workers=args.workers,
        progress=progress,
        address=args.address,
    )
    print(file=sys.stderr)
    summary.pop("episodes_detail")
    print(json.dumps(summary) if args.json else references_table(summary), end="\n")
    return 0


def _floats(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _seed(high: int = (1 << 64) - 1):
    """Return an argparse type: an integer seed in ``[0, high]`` (the tasks' seeds: 64-bit)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if not 0 <= value <= high:
            bound = "2**64 - 1" if high == (1 << 64) - 1 else f"{high:,}"
            raise argparse.ArgumentTypeError(f"must be an integer in [0, {bound}], got {value}")
        return value

    return parse


def _address_argument(parser) -> None:
    parser.add_argument(
        "--address",
        help="a running Ray cluster's address (ray start --head prints it; 'auto': the local "
        "one; default RAY_ADDRESS, else Ray embedded here); needs the scale extra",
    )


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of the ``visco-gym`` command."""
    parser = argparse.ArgumentParser(
        prog="visco-gym",
        description="Time-aware grasping with viscoelastic fingertips (Li & Ma model).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    fig = sub.add_parser("figures", help="regenerate the paper's simulated figures (PNG + CSV)")
    fig.add_argument("--out", required=True, type=Path, help="output folder")
    fig.add_argument(
        "--creep", choices=CREEP_DEFINITIONS, default="exact", help="creep-modulus definition"
    )
    fig.add_argument(
        "--only", nargs="+", metavar="FIG", help="only these figures (e.g. fig02 fig10b)"
    )
    fig.set_defaults(run=_figures)

    cfg = sub.add_parser("config", help="print a task's default configuration as commented YAML")
    from .registration import TASKS

    cfg.add_argument("task", choices=sorted(TASKS), help="a registered task's name")
    cfg.set_defaults(run=_config)

    demo = sub.add_parser(
        "demo",
        help="run one episode and save it as an animated GIF",
        description="Run one episode (random actions unless --action or --policy) and save a "
        "GIF; a tactile task's readings are drawn beside the gripper.",
    )
    demo.add_argument("--env", default="visco_gym/Preload-v0", help="environment id")
    demo.add_argument(
        "--out",
        required=True,
        type=Path,
        help="GIF file to write, or MP4 (needs imageio's ffmpeg plugin: "
        "pip install 'imageio[ffmpeg]')",
    )
    demo.add_argument("--seed", type=_seed(), default=0, help="task seed (and of random actions)")
    demo.add_argument(
        "--action", nargs="+", type=_floats, help="the action at every step, in [-1, 1]"
    )
    demo.add_argument(
        "--interval", type=_floats, default=0.02, help="simulated s between frames (PyBullet)"
    )
    demo.add_argument(
        "--policy",
        help="play a named policy of the task: a heuristic, optimum, or for a tactile task "
        "blind or estimate-then-act",
    )
    demo.add_argument("--fps", type=int, default=25, help="frames per second of the GIF")
    demo.add_argument(
        "--full-stepping",
        action="store_true",
        help="PyBullet: step every hold at 1 kHz (timing.fast_forward: false), so that the "
        "frames film the creep while the grasp waits",
    )
    demo.set_defaults(run=_demo)

    tr = sub.add_parser(
        "train",
        help="train an SB3 agent from a YAML config (configs/agents/)",
        description="Train one run per seed into OUT/seed_<s>/ (model, config, metrics, logs).",
    )
    tr.add_argument("--config", required=True, help="agent config YAML (configs/agents/*.yaml)")
    tr.add_argument("--env", help="environment id (overrides the config)")
    tr.add_argument("--timesteps", type=int, help="training steps (overrides the config)")
    tr.add_argument(
        "--seed", type=_seed(2**31 - 1), help="train this seed only (as the config's seeds)"
    )
    tr.add_argument("--out", type=Path, help="output folder (default runs/<config name>)")
    tr.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    tr.add_argument("--overwrite", action="store_true", help="replace a run already in --out")
    tr.add_argument("--quiet", action="store_true", help="no progress bar")
    tr.set_defaults(run=_train)

    ev = sub.add_parser(
        "evaluate",
        help="evaluate a trained run against the heuristics and the analytic optimum",
        description="Report (Markdown, JSON, PNG) of a run's policy, the heuristics and the "
        "optimum on the same held-out seeded tasks.",
    )
    ev.add_argument(
        "--run", dest="run_dir", required=True, help="run folder (OUT/seed_<s> of visco-gym train)"
    )
    ev.add_argument("--env", help="environment id (default: the run's)")
    ev.add_argument("--episodes", type=int, default=200, help="held-out tasks")
    ev.add_argument("--out", type=Path, help="report folder (default RUN/evaluation_<env>)")
    ev.add_argument(
        "--workers",
        type=int,
        default=1,
        help="workers sharing every policy's tasks, Ray's if installed, else local processes "
        "(the report is the same)",
    )
    _address_argument(ev)
    ev.set_defaults(run=_evaluate)

    sw = sub.add_parser(
        "sweep",
        help="sweep an agent config's hyperparameters on Ray Tune (the scale extra)",
        description="Trials of an agent config over a search space (configs/sweeps/*.yaml), each "
        "one visco-gym train reporting its evaluations; writes OUT/trials.csv, OUT/best.yaml (a "
        "ready agent config) and OUT/sweep.png. docs/scale.md.",
    )
    sw.add_argument("--config", required=True, help="sweep config YAML (configs/sweeps/*.yaml)")
    _address_argument(sw)
    sw.add_argument("--trials", type=int, help="trials Optuna samples (overrides search.trials)")
    sw.add_argument("--timesteps", type=int, help="training steps of every trial")
    sw.add_argument("--out", type=Path, help="output folder (default runs/sweeps/<config name>)")
    sw.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep in --out: finished trials kept, the others from their last "
        "checkpoint",
    )
    sw.set_defaults(run=_sweep)

    ref = sub.add_parser(
        "references",
        help="mean return of a tactile task's clairvoyant, blind and estimate-then-act "
        "references and its heuristics over the same seeded tasks",
    )
    ref.add_argument("--env", required=True, help="environment id (a tactile task)")
    ref.add_argument("--episodes", type=int, default=500, help="seeded tasks")
    ref.add_argument("--seed", type=_seed(), default=3_000_000, help="seed of the first task")
    ref.add_argument(
        "--workers", type=int, default=1, help="workers sharing the tasks (as for evaluate)"
    )
    _address_argument(ref)
    ref.add_argument("--json", action="store_true", help="print one JSON object")
    ref.set_defaults(run=_references)

    fm = sub.add_parser(
        "fit-material",
        help="fit a fingertip material to a measured relaxation or creep test",
        description="Fit the shear relaxation modulus (a Prony series) to a test-machine file "
        "and write a material YAML that every environment takes as its material.",
    )
    fm.add_argument("file", type=Path, help="the test's data (CSV-like text)")
    fm.add_argument("--test", required=True, choices=("relaxation", "creep"))
    fm.add_argument(
        "--columns",
        default="time,displacement,force",
        help="the time, displacement and force columns: header names or positions from 1",
    )
    fm.add_argument("--units", default="s,mm,N", help="their units (s|ms|min, m|mm|um, N|kN|mN)")
    fm.add_argument("--length", type=_floats, required=True, help="gauge length L0, m")
    fm.add_argument("--area", type=_floats, required=True, help="cross-section A0, m^2")
    fm.add_argument("--nu", type=_floats, default=0.48, help="Poisson's ratio of the material")
    fm.add_argument(
        "--fit-until", type=_floats, help="fit the data up to this time (s); predict the rest"
    )
    fm.add_argument("--max-branches", type=int, default=10, help="the most Maxwell branches")
    fm.add_argument(
        "--bootstrap", type=int, default=20, help="block-bootstrap replicates (standard errors)"
    )
    fm.add_argument("--seed", type=_seed(), default=0, help="seed of the bootstrap")
    fm.add_argument("--name", help="the material's name (default: the file's, and the test)")
    fm.add_argument("--out", type=Path, required=True, help="material YAML to write")
    fm.add_argument("--plot", type=Path, help="PNG of data, fit, residuals and spectrum")
    fm.add_argument("--json", action="store_true", help="print one JSON object")
    fm.set_defaults(run=_fit_material)

    met = sub.add_parser(
        "metrics",
        help="evaluate one case of Section III and print JSON",
        description="Evaluate a case; every numeric option takes one value or several (broadcast).",
    )
    met.add_argument("case", choices=("single", "two-finger", "three-finger"))
    met.add_argument(
        "--time",
        "-t",
        nargs="+",
        type=_floats,
        default=[0.0],
        help="time since the lift or closing, s",
    )
    met.add_argument(
        "--force", "-f", nargs="+", type=_floats, default=[5.0], help="normal force per finger, N"
    )
    met.add_argument("--loading", choices=LOADINGS, default="loaded")
    met.add_argument("--creep", choices=CREEP_DEFINITIONS, default="exact")
    met.add_argument(
        "--preload", nargs="+", type=_floats, default=[0.0], help="normal-force hold before t, s"
    )
    met.add_argument(
        "--gamma", nargs="+", type=_floats, default=[1.0], help="viscosity coefficient (Eq. 11)"
    )
    met.add_argument("--offset", nargs="+", type=_floats, help="two-finger: contact offset X, m")
    met.add_argument(
        "--half-width", type=_floats, default=0.03, help="two-finger: object half width, m"
    )
    met.add_argument("--theta", nargs="+", type=_floats, help="three-finger: angle theta, rad")
    met.add_argument("--radius", type=_floats, default=0.04, help="three-finger: sphere radius, m")
    met.add_argument("--mismatch", action="store_true", help="three-finger: fingertips 2-3 elastic")
    met.add_argument("--r-f", type=_floats, default=0.1, help="fingertip radius of curvature, m")
    met.add_argument(
        "--r-b", type=_floats, default=float("inf"), help="single: object radius, m (inf: flat)"
    )
    met.add_argument("--material", help="YAML file of a fingertip material (default VHB 4910)")
    met.add_argument("--pretty", action="store_true", help="indent the JSON")
    met.set_defaults(run=_metrics)
    return parser


def main(argv=None) -> int:
    """Run the ``visco-gym`` command; errors in the input exit with status 2 and one line."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, RuntimeError) as exc:
        parser.exit(2, f"visco-gym {args.command}: error: {exc}\n")


if __name__ == "__main__":
    sys.exit(main())
