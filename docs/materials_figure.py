"""Draw docs/images/vhb4910_fit.png: the measured VHB 4910 relaxation test fitted.

The data (Chongran-Zhao/VHB4910_data, ``single-step-relaxation/original_data/1d5.csv``) are not
part of this project (no license); give their path:

    python docs/materials_figure.py PATH/TO/1d5.csv [--out docs/images/vhb4910_fit.png]

The fit is ``visco-gym fit-material FILE --test relaxation --columns 1,2,3 --units s,mm,N
--length 0.08 --area 22e-6`` (gauge length 80 mm, A0 = 22 mm^2 from the source's own script),
drawn with the Hossain (2012) preset's shear relaxation modulus beside it.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from visco_gym.materials.command import fit_file, plot_fit
from visco_gym.model import VHB4910


def main(argv=None) -> None:
    """Fit the file, draw the figure, print both fits' summaries as JSON."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("data", type=Path)
    parser.add_argument("--out", type=Path, default=Path("docs/images/vhb4910_fit.png"))
    args = parser.parse_args(argv)
    columns, units = ("1", "2", "3"), ("s", "mm", "N")
    fit, _, summary, (t, stress) = fit_file(args.data, "relaxation", columns, units, 0.08, 22e-6)
    title = (
        f"VHB 4910, relaxation at stretch {summary['stretch']}: {fit.branches} branches, "
        f"RMS {100 * summary['rms_relative_error']:.2f} % over the hold"
    )
    plot_fit(fit, t, stress, args.out, title, reference=VHB4910)
    _, _, later, _ = fit_file(args.data, "relaxation", columns, units, 0.08, 22e-6, fit_until=600.0)
    print(json.dumps({"full": summary, "fit_until_600": later}, indent=1, default=str))


if __name__ == "__main__":
    main()
