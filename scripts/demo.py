"""The demo behind ``make demo``: a representative subset of the paper's examples.

    python scripts/demo.py [--out results]

Runs, with the scenario files in ``scenarios/``:

* Example 1 (rectangular rigid tank, harmonic surge), linear and non-linear;
* Example 2 (the same tank pitching), linear;
* Example 3 (annular tank, El Centro 1940, the record from ``../shared/data``), linear;
* Example 5 (clamped-free composite cylinder, resonant base acceleration): the rigid
  tank and the flexible [0/90] and [45/-45] glass/epoxy tanks (linear fluid, density
  1900 kg/m^3; the paper's 10.09e6 kg/m^3 needs dt = 0.000625 s to converge and takes
  minutes per run, docs/verification.md: run those scenarios on their own);
* the swirl study (an upright cylinder forced at its first sloshing resonance, the 3-D
  non-linear fluid started on the stable swirling wave, 40 periods, about a minute),

writes one HDF5 results file per run and the figures (paper Figs. 3-7, 10 and the
coupling iterations, the swirl portrait) into ``OUT`` and ``OUT/figures``, prints the
dry/wet/sloshing frequencies of the paper's [0/90] tank and a summary table. About a
minute and a half on two cores (25 s on 2026-12-22 on a quiet machine, 41 s loaded,
before the swirl study was added; it takes 65 s on its own).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

#: every case runs at its shipped, converged default resolution (docs/verification.md)
CASES = (
    "example1_linear",
    "example1_nonlinear",
    "example2_pitch_linear",
    "example3_elcentro_linear",
    "example5_rigid_linear",
    "example5_crossply_glass_epoxy_linear",
    "example5_angleply_glass_epoxy_linear",
    "swirl_cylinder_nonlinear_3d",
)
#: cases that read an earthquake record from ../shared/data (skipped, with the reason, where it is missing)
RECORD_CASES = ("example3_elcentro_linear",)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "results"), help="results folder (default results/)")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    import paper_figures

    from cosim.app.runner import run, summary_text
    from cosim.app.scenario import ScenarioError, build, load_scenario
    from cosim.studies import modes

    rows = []
    status = 0
    for case in CASES:
        path = ROOT / "scenarios" / f"{case}.toml"
        try:
            sc = load_scenario(path)
            if case in RECORD_CASES:
                build(sc)  # a missing record is found here, before a results file exists
        except ScenarioError as e:
            if case in RECORD_CASES:  # no record on this machine: the message says where it comes from
                print(f"skipping {case}: {e}", file=sys.stderr)
                rows.append((case, "skipped", 0, 0.0))
                continue
            print(e, file=sys.stderr)
            return 2
        t0 = time.perf_counter()
        res = run(sc, out / f"{case}.h5", progress=True)
        wall = time.perf_counter() - t0
        print(summary_text(res))
        rows.append((case, res.status, res.steps, wall))
        if res.status != "completed":
            status = 1

    print("\nNatural frequencies of the Example 5 [0/90] tank, the paper's density (cosim modes, n = 1):")
    res = modes.analyse(build(load_scenario(ROOT / "scenarios" / "example5_crossply_linear.toml")), count=3)
    print(modes.format_table(res))

    figs = paper_figures.make_all(out, out / "figures")
    print("\nfigures:")
    for p in figs:
        print(f"  {p}")
    print("\n{:38s} {:>10s} {:>7s} {:>9s}".format("case", "status", "steps", "wall s"))
    for case, st, steps, wall in rows:
        print(f"{case:38s} {st:>10s} {steps:7d} {wall:9.2f}")
    return status


if __name__ == "__main__":
    raise SystemExit(main())
