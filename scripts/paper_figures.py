"""Figures of the paper's examples from results files (docs/verification.md).

    python scripts/paper_figures.py [--results DIR] [--out DIR] [--size 1000x600]

Reads the results written by ``cosim run scenarios/<case>.toml`` (default
``results/<case>.h5``) and writes, for every case whose files exist, a PNG named
after the paper's figure it corresponds to:

==================================  ==========================================  ===========
file                                content                                     paper
==================================  ==========================================  ===========
fig3_example1_wall_elevation.png    wall elevation, linear, non-linear, exact    Fig. 3
fig4_example1_velocity.png          velocity vectors (non-linear) at two times   Fig. 4
fig5_example2_pitch.png             wall elevation under pitch, lin/non-lin      Fig. 5
fig6_example3_elcentro.png          outer-wall elevation, El Centro, lin/non-lin Fig. 6 [*]
fig7_elcentro_record.png            the S90W accelerogram                        Fig. 7 [*]
fig8_example4_midspan.png           mid-span radial deflection, lin/non-lin      Fig. 8
fig10_example5_rigid_flexible.png   wall elevation, rigid vs [0/90] vs [45/-45]  Fig. 10
fig11_example5_angleply_edge.png    free-edge deflection [45/-45], lin/non-lin   Fig. 11
fig12_example5_crossply_edge.png    free-edge deflection [0/90], lin/non-lin     Fig. 12
flexible_walls_planar.png           Example 1 tank, rigid vs flexible walls      (new)
coupling_iterations.png             iterations per step of the coupled runs      (new)
swirl_cylinder_portrait.png         swirl: elevation at 90 deg against 0 deg     (new)
swirl_cylinder_wall.png             swirl: wall elevation at 0 and 90 deg        (new)
==================================  ==========================================  ===========

[*] the paper's captions of Figs. 6 and 7 are swapped relative to its text; we
number them as the text does.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from cosim.app.plotting import overlay, parse_size, plot_curves, plot_series, plot_velocity, save  # noqa: E402
from cosim.app.recorder import Results  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _overlay(out: Path, size, title: str, ylabel: str, curves, scale: float = 1.0, note: str = ""):
    """``curves``: list of (label, path, monitor, style); missing files are skipped."""
    fig = overlay(curves, size, title=title, ylabel=ylabel, scale=scale, note=note)
    return None if fig is None else save(fig, out)


def fig3(res: Path, out: Path, size):
    lin, non = res / "example1_linear.h5", res / "example1_nonlinear.h5"
    reference = []
    try:  # the exact linear modal solution (docs/fluid.md)
        from components.fluid.exact import rectangular_surge_response

        tt = np.linspace(0.0, 10.0, 2001)
        # a = -X0 w^2 sin(w t) = X0 w^2 cos(w t + pi/2)
        eta = rectangular_surge_response(1.8, 0.6, tt, 0.9, harmonic=(0.002 * 5.5**2, 5.5, math.pi / 2))
        reference.append(("linear, exact modal series", tt, eta, ":"))
    except Exception:  # pragma: no cover - the figure is still useful without it
        pass
    fig = overlay(
        [("linear", lin, "fluid.eta_wall_right", "-"), ("non-linear", non, "fluid.eta_wall_right", "--")],
        size,
        title="Example 1: rectangular tank 1.8 m x 0.6 m, surge 2 mm sin(5.5 t) (paper Fig. 3)",
        ylabel="free-surface elevation at the right wall (mm)",
        scale=1e3,
        reference=reference,
    )
    return None if fig is None else save(fig, out / "fig3_example1_wall_elevation.png")


def fig4(res: Path, out: Path, size):
    non = res / "example1_nonlinear.h5"
    if not non.exists():
        return None
    paths = []
    with Results(non) as r:
        if not len(r.snapshot_times):
            return None
        for t in (6.0, 9.0):
            fig = plot_velocity(r, time=t, size=size)
            paths.append(save(fig, out / f"fig4_example1_velocity_t{t:g}.png"))
    return paths


def fig7(out: Path, size, record: Path):
    if not record.exists():
        return None
    from components.excitation.records import read_record

    rec = read_record(record)
    i = int(np.argmax(np.abs(rec.values)))
    fig = plot_series(
        rec.times,
        rec.values,
        size,
        ylabel="ground acceleration (g)",
        title=f"El Centro 1940, S90W (E-W) component: PGA {abs(rec.values[i]):.4f} g at "
        f"{rec.times[i]:.2f} s (paper Fig. 7)",
    )
    return save(fig, out / "fig7_elcentro_record.png")


def coupling_iterations(res: Path, out: Path, size):
    cases = [
        ("Example 4 linear", "example4_linear.h5"),
        ("Example 5 [0/90] paper density", "example5_crossply_linear.h5"),
        ("Example 5 [0/90] 1900 kg/m^3", "example5_crossply_glass_epoxy_linear.h5"),
        ("Example 1 flexible walls", "example1_flexible_walls_linear.h5"),
    ]
    curves = []
    for label, name in cases:
        p = res / name
        if not p.exists():
            continue
        with Results(p) as r:
            it = r.coupling("iterations")
            t = r.time[1 : it.size + 1] if r.time.size > it.size else r.time[: it.size]
        curves.append((f"{label}: mean {np.mean(it[1:]) if it.size > 1 else it.mean():.2f}", t, it, "-"))
    if not curves:
        return None
    fig = plot_curves(
        curves, size, title="Implicit coupling, IQN-ILS: iterations per step", ylabel="coupling iterations per step"
    )
    return save(fig, out / "coupling_iterations.png")


def swirl(res: Path, out: Path, size):
    """The swirl study (scenarios/swirl_cylinder_nonlinear_3d.toml; docs/verification.md "Swirl on the
    3-D model"): its portrait and its wall elevation at 0 and 90 degrees."""
    p = res / "swirl_cylinder_nonlinear_3d.h5"
    if not p.exists():
        return None
    from cosim.app.plots3d import plot_3d

    with Results(p) as r:
        return [
            save(plot_3d(r, "swirl", size=(size[1], size[1])), out / "swirl_cylinder_portrait.png"),
            save(plot_3d(r, "wall3d", size=size), out / "swirl_cylinder_wall.png"),
        ]


def make_all(results: Path, out: Path, size=(1000, 600), record: Path | None = None) -> list[Path]:
    """Every figure whose results exist; returns the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    r = results
    record = record or (ROOT.parent / "shared" / "data" / "I-ELC270.AT2")
    made = [
        fig3(r, out, size),
        fig4(r, out, size),
        _overlay(
            out / "fig5_example2_pitch.png",
            size,
            "Example 2: pitch 0.8 deg cos(5.5 t) about the base centre (paper Fig. 5)",
            "free-surface elevation at the right wall (mm)",
            [
                ("linear", r / "example2_pitch_linear.h5", "fluid.eta_wall_right", "-"),
                ("non-linear", r / "example2_pitch_nonlinear.h5", "fluid.eta_wall_right", "--"),
            ],
            1e3,
        ),
        _overlay(
            out / "fig6_example3_elcentro.png",
            size,
            "Example 3: annular tank, El Centro S90W (paper Fig. 6, caption swapped in the paper)",
            "free-surface elevation at the outer wall (m)",
            [
                ("linear", r / "example3_elcentro_linear.h5", "fluid.eta_wall_outer", "-"),
                ("non-linear (meridian)", r / "example3_elcentro_nonlinear_meridian.h5", "fluid.eta_wall_outer", "--"),
            ],
        ),
        fig7(out, size, record),
        _overlay(
            out / "fig8_example4_midspan.png",
            size,
            "Example 4: SS aluminium cylinder with water annulus, base acc. 0.0254 sin(500 t) (paper Fig. 8)",
            "mid-span radial deflection (um)",
            [
                ("linear", r / "example4_linear.h5", "structure.w_mid_span", "-"),
                ("non-linear", r / "example4_nonlinear.h5", "structure.w_mid_span", "--"),
            ],
            1e6,
        ),
        _overlay(
            out / "fig10_example5_rigid_flexible.png",
            size,
            "Example 5: slosh height at the wall, rigid vs flexible composite tank (paper Fig. 10)",
            "free-surface elevation at the wall (mm)",
            [
                ("rigid", r / "example5_rigid_linear.h5", "fluid.eta_wall_outer", "-"),
                ("[0/90], paper density", r / "example5_crossply_linear.h5", "fluid.eta_wall_outer", "--"),
                ("[45/-45], paper density", r / "example5_angleply_linear.h5", "fluid.eta_wall_outer", ":"),
                ("[0/90], 1900 kg/m^3", r / "example5_crossply_glass_epoxy_linear.h5", "fluid.eta_wall_outer", "-."),
            ],
            1e3,
            note="linear fluid; base acceleration 0.0254 m/s^2 at 0.9237 Hz",
        ),
        _overlay(
            out / "fig11_example5_angleply_edge.png",
            size,
            "Example 5: free-edge radial deflection, [45/-45], paper density (paper Fig. 11)",
            "free-edge radial deflection (um)",
            [
                ("linear", r / "example5_angleply_linear.h5", "structure.w_free_edge", "-"),
                ("non-linear", r / "example5_angleply_nonlinear.h5", "structure.w_free_edge", "--"),
            ],
            1e6,
        ),
        _overlay(
            out / "fig12_example5_crossply_edge.png",
            size,
            "Example 5: free-edge radial deflection, [0/90], paper density (paper Fig. 12)",
            "free-edge radial deflection (um)",
            [
                ("linear", r / "example5_crossply_linear.h5", "structure.w_free_edge", "-"),
                ("non-linear", r / "example5_crossply_nonlinear.h5", "structure.w_free_edge", "--"),
            ],
            1e6,
        ),
        _overlay(
            out / "flexible_walls_planar.png",
            size,
            "Example 1 tank: rigid vs flexible (5 mm aluminium cantilever) side walls",
            "free-surface elevation at the right wall (mm)",
            [
                ("rigid, linear", r / "example1_linear.h5", "fluid.eta_wall_right", "-"),
                ("flexible, linear", r / "example1_flexible_walls_linear.h5", "fluid.eta_wall_right", "--"),
                ("flexible, non-linear", r / "example1_flexible_walls_nonlinear.h5", "fluid.eta_wall_right", ":"),
            ],
            1e3,
        ),
        coupling_iterations(r, out, size),
        swirl(r, out, size),
    ]
    paths: list[Path] = []
    for m in made:
        if m is None:
            continue
        paths.extend(m if isinstance(m, list) else [m])
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=str(ROOT / "results"), help="folder of the results files")
    ap.add_argument("--out", default=None, help="folder for the PNGs (default RESULTS/figures)")
    ap.add_argument("--size", default="1000x600", help="pixel size WxH (default 1000x600)")
    a = ap.parse_args(argv)
    res = Path(a.results)
    out = Path(a.out) if a.out else res / "figures"
    for p in make_all(res, out, parse_size(a.size)):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
