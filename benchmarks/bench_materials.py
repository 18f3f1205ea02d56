"""Time to fit a measured relaxation test on one core: read, fit, and the bootstrap.

A synthetic 90,000-sample file (1800 s at 50 Hz of Hossain's VHB 4910, a 2 s ramp with an
overshoot, 0.1 % noise), written as a Chinese test machine exports it (GBK header, units row,
quoted numbers, CRLF, duplicated timestamps: tests/materials/test_command.py's
``machine_file``), is fitted by ``visco_gym.materials.command.fit_file`` as
``visco-gym fit-material`` does: without the bootstrap (the goal: <= 2 s) and with the
command's default 20 replicates. ``--data FILE`` times a file of your own instead (with
``--columns``, ``--length``, ``--area``).

Run:  python benchmarks/bench_materials.py [--repeats 5] [--json out.json]
Medians of ``--repeats`` timed runs after a warm-up.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.materials, from a clone
from timing import median_time  # noqa: E402  (benchmarks/timing.py, beside this script)

from tests.materials.test_command import A0, L0, machine_file  # noqa: E402
from visco_gym.materials.command import fit_file  # noqa: E402

GOAL_S = 2.0


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--data", type=Path, help="a test file of your own")
    parser.add_argument("--columns", default="时间,位移,力")
    parser.add_argument("--length", type=float, default=L0)
    parser.add_argument("--area", type=float, default=A0)
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args(argv)
    columns = args.columns.split(",")
    with tempfile.TemporaryDirectory() as folder:
        path = args.data or machine_file(Path(folder) / "vhb4910_synthetic.csv")
        lines = sum(1 for _ in open(path, "rb"))

        def fit(bootstrap):
            return fit_file(
                path,
                "relaxation",
                columns,
                ("s", "mm", "N"),
                args.length,
                args.area,
                bootstrap=bootstrap,
            )

        summary = fit(0)[2]
        plain = median_time(lambda: fit(0), args.repeats)
        with_bootstrap = median_time(lambda: fit(20), max(args.repeats // 2, 1))
    result = {
        "rows": lines,
        "fit_s": plain,
        "fit_with_bootstrap_20_s": with_bootstrap,
        "goal_s": GOAL_S,
        "branches": summary["branches"],
        "rms_relative_error": summary["rms_relative_error"],
    }
    print(
        f"{lines:,} rows: fit {plain:.2f} s (goal <= {GOAL_S} s), with a 20-replicate "
        f"bootstrap {with_bootstrap:.2f} s; {summary['branches']} branches, RMS relative "
        f"error {100 * summary['rms_relative_error']:.2f} %"
    )
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
