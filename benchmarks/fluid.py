"""Fluid benchmark: speed and accuracy of the potential-flow component (docs/fluid.md section 9).

Cases:

* ``example1``: the paper's Example 1 (rectangular tank 1.8 m x 0.6 m, surge
  x_g = 2 mm sin(5.5 t)), 10 s at dt = 0.01 s, linear and non-linear, meshes
  40x12 (default), 80x24, 160x48; the error is the largest deviation of the
  right-wall elevation from the exact linear modal solution, relative to its
  peak (for the non-linear model that is mostly the non-linear effect itself,
  about 1 %).
* ``cylinder`` / ``annulus``: linear forced response from rest to a surge
  acceleration 0.1 sin(4 t) m/s^2 (10 s) against the Bessel modal series
  (cylinder R = h = 0.508 m, the paper's Example 5 tank; annulus 1 m / 2 m /
  1 m, its Example 3), and the non-linear cylinder under Example 5's resonant
  forcing (1 in/s^2 = 0.0254 m/s^2 at 0.9237 Hz, 5 s).

* ``example1-shipped``: the non-linear Example 1 at the shipped resolution
  (12 x 3 elements of order 4, dt = 0.04 s) beside the paper's bilinear 40 x 12
  at dt = 0.01 s (the "Q4" discretisation), both against a converged
  non-linear solution (40 x 12 of order 4, dt = 0.005 s, computed once here).
* ``example1-scenario``: ``scenarios/example1_nonlinear.toml`` as shipped, its stepping
  (``master.run`` after ``initialize``) timed as in docs/fluid.md section 9.1, best of 3;
  the record adds ``cpu_time_s`` and ``load_average``.
* ``scaling``: the non-linear Example 1 step cost at steady state (after 5
  warm-up steps that include the run's one factorisation; best of 3 x 10
  steps) on meshes of order 4 from 533 to about 50,000 nodes, kept-factor
  solver: the growth exponent of the cost per step.

* ``example3-3d``: the 3-D fluids (docs/fluid.md section 11) on the Example 3 annulus under
  El Centro (E-W on surge, N-S on sway; ``../shared/data``, skipped when absent): the linear
  3-D model over the whole 30 s (20 x 10 of order 4, harmonics 0..4), and the non-linear
  3-D model's cost per step over the first 1 s (10 x 5 of order 4) at harmonics
  N = 2, 4, 8 (``harmonics`` in the record; ``dofs`` = free nodes times the 2N + 1 angles):
  how the cost grows with the circumferential resolution; and at the shipped
  ``example3_elcentro_nonlinear`` resolution (20 x 10, N = 4, ``end_filter`` in the record).

    python benchmarks/fluid.py [--json FILE] [--quick] [--only-3d]

Prints a table (wall time, steps per second, error, factorisations per step,
CG iterations per solve) and the growth exponent of the cost per step with the
node count; ``--json`` writes a list of records ``{case, model, mesh, order,
nodes, dofs, steps, dt, wall_time_s, max_error_rel_peak, factorizations_per_step,
iterations_per_solve}`` (``dofs``: the unknowns of the Laplace solve, the free
nodes; the 3-D records add ``process_peak_rss_mb``, the process's peak resident memory
after the case). ``--quick`` runs the default meshes only. Timings are of this machine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from components.excitation.motion import HarmonicMotion, RigidBodyMotion  # noqa: E402
from components.fluid import AnnularTank, CylindricalTank, MeshSpec, PotentialFlowFluid, RectangularTank  # noqa: E402
from components.fluid.exact import axisymmetric_surge_response, rectangular_surge_response  # noqa: E402


def _run(fluid: PotentialFlowFluid, wall: str, steps: int, dt: float):
    """Initialise, then time ``steps`` steps (the best of the timing is the run itself)."""
    fluid.initialize(0.0)
    eta = np.empty(steps + 1)
    eta[0] = fluid.get_output(f"eta_wall_{wall}")[0]
    t0 = time.perf_counter()
    for k in range(steps):
        fluid.step(k * dt, dt)
        eta[k + 1] = fluid.get_output(f"eta_wall_{wall}")[0]
    return time.perf_counter() - t0, eta


def _record(case, model, spec, fluid, steps, wall_time, error, dt=0.01):
    st = getattr(fluid.model, "solver", None)
    stats = st.stats if st is not None else None
    return {
        "case": case,
        "model": model,
        "mesh": f"{spec.nx}x{spec.nz}",
        "order": int(spec.order),
        "nodes": int(fluid.model.mesh.n_nodes),
        "dofs": int(fluid.model.asm.n_free),
        "steps": int(steps),
        "dt": float(dt),
        "wall_time_s": round(float(wall_time), 4),
        "max_error_rel_peak": None if error is None else float(error),
        # the linear model factorises once at construction (none per step)
        "factorizations_per_step": 0.0 if stats is None else stats.factorizations / steps,
        "iterations_per_solve": None if stats is None or not stats.solves else stats.iterations / stats.solves,
    }


def example1_shipped():
    """Non-linear Example 1: shipped (order 4) beside the paper's bilinear mesh,
    against a converged non-linear solution."""
    motion = RigidBodyMotion(surge=HarmonicMotion(0.002, 5.5))
    ref_dt = 0.005
    ref = PotentialFlowFluid("fluid", RectangularTank(1.8, 0.6), "nonlinear", motion, mesh=MeshSpec(40, 12, order=4))
    _, eta_ref = _run(ref, "right", int(round(10.0 / ref_dt)), ref_dt)
    out = []
    for spec, dt in ((MeshSpec(12, 3, order=4), 0.04), (MeshSpec(40, 12), 0.01)):
        steps = int(round(10.0 / dt))
        f = PotentialFlowFluid("fluid", RectangularTank(1.8, 0.6), "nonlinear", motion, mesh=spec)
        wt, eta = _run(f, "right", steps, dt)
        stride = int(round(dt / ref_dt))
        err = float(np.max(np.abs(eta - eta_ref[::stride])) / np.max(np.abs(eta_ref)))
        out.append(_record("example1-shipped", "nonlinear", spec, f, steps, wt, err, dt))
    return out


def shipped_scenario(repeats: int = 3):
    """``scenarios/example1_nonlinear.toml`` as shipped, the way docs/fluid.md section 9.1
    times it: build, ``master.initialize``, then ``master.run`` over the whole 10 s; the
    best of ``repeats`` stepping times (wall clock and process CPU time: on a shared
    machine the CPU time is the steadier of the two)."""
    from cosim.app.scenario.building import build
    from cosim.app.scenario.loading import load_scenario

    path = Path(__file__).resolve().parents[1] / "scenarios" / "example1_nonlinear.toml"
    best, best_cpu = math.inf, math.inf
    for _ in range(repeats):
        sc = load_scenario(path)
        master = build(sc).master
        master.initialize(0.0)
        fluid = next(c for c in master.components if c.name == "fluid")
        t0, c0 = time.perf_counter(), time.process_time()
        master.run(float(sc.run["t_end"]), float(sc.run["dt"]))
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    dt = float(sc.run["dt"])
    steps = int(round(float(sc.run["t_end"]) / dt))
    rec = _record("example1-scenario", "nonlinear", fluid.model.mesh.spec, fluid, steps, best, None, dt)
    rec["cpu_time_s"] = round(best_cpu, 4)
    rec["load_average"] = round(os.getloadavg()[0], 2)
    return [rec]


def scaling(quick: bool):
    """Cost per non-linear step at steady state: 5 warm-up steps (the run's one
    factorisation happens there), then 30 timed steps, best of 3 repeats of 10."""
    motion = RigidBodyMotion(surge=HarmonicMotion(0.002, 5.5))
    sizes = [(10, 3), (20, 6), (40, 12)] if quick else [(10, 3), (20, 6), (40, 12), (80, 20), (112, 28)]
    out = []
    dt = 0.005
    for nx, nz in sizes:
        spec = MeshSpec(nx, nz, order=4)
        f = PotentialFlowFluid("fluid", RectangularTank(1.8, 0.6), "nonlinear", motion, mesh=spec)
        f.initialize(0.0)
        for k in range(5):
            f.step(k * dt, dt)
        best = math.inf
        for rep in range(3):
            t0 = time.perf_counter()
            for k in range(10):
                f.step((5 + 10 * rep + k) * dt, dt)
            best = min(best, time.perf_counter() - t0)
        out.append(_record("scaling", "nonlinear", spec, f, 10, best, None, dt))
        # factorisations per step over the whole run (35 steps)
        out[-1]["factorizations_per_step"] = f.model.solver.stats.factorizations / 35
    return out


def example1(meshes, models=("linear", "nonlinear")):
    dt, steps = 0.01, 1000
    motion = RigidBodyMotion(surge=HarmonicMotion(0.002, 5.5))
    t = np.arange(steps + 1) * dt
    ref = rectangular_surge_response(1.8, 0.6, t, 0.9, harmonic=(0.002 * 5.5**2, 5.5, math.pi / 2))
    out = []
    for model in models:
        for spec in meshes:
            f = PotentialFlowFluid("fluid", RectangularTank(1.8, 0.6), model, motion, mesh=spec)
            wt, eta = _run(f, "right", steps, dt)
            err = float(np.max(np.abs(eta - ref)) / np.max(np.abs(ref)))
            out.append(_record("example1", model, spec, f, steps, wt, err))
    return out


def axisymmetric(quick: bool):
    dt, steps = 0.01, 1000
    a, w = 0.1, 4.0
    motion = RigidBodyMotion(surge=HarmonicMotion(a, w, quantity="acceleration"))
    t = np.arange(steps + 1) * dt
    out = []
    for case, geo, inner, outer in (
        ("cylinder", CylindricalTank(0.508, 0.508), 0.0, 0.508),
        ("annulus", AnnularTank(1.0, 2.0, 1.0), 1.0, 2.0),
    ):
        specs = [MeshSpec.default_for(geo)]
        if not quick:
            specs.append(specs[0].refined(2))
        ref = axisymmetric_surge_response(case, inner, outer, geo.depth, outer, t=t, harmonic=(a, w, -math.pi / 2))
        for spec in specs:
            f = PotentialFlowFluid("fluid", geo, "linear", motion, mesh=spec)
            wt, eta = _run(f, "outer", steps, dt)
            err = float(np.max(np.abs(eta - ref)) / np.max(np.abs(ref)))
            out.append(_record(case, "linear", spec, f, steps, wt, err))
    geo = CylindricalTank(0.508, 0.508)
    ex5 = RigidBodyMotion(surge=HarmonicMotion(0.0254, 2 * math.pi * 0.9237, quantity="acceleration"))
    f = PotentialFlowFluid("fluid", geo, "nonlinear", ex5)
    wt, _ = _run(f, "outer", 500, dt)
    out.append(_record("cylinder-example5", "nonlinear", f.model.mesh.spec, f, 500, wt, None))
    return out


def _elcentro():
    """The two El Centro components (E-W, N-S) as accelerations, or None when the records are absent."""
    from components.excitation.motion import TabulatedAcceleration
    from components.excitation.records import read_record

    data = Path(__file__).resolve().parents[2] / "shared" / "data"
    out = []
    for name in ("I-ELC270.AT2", "I-ELC180.AT2"):
        f = data / name
        if not f.exists():
            return None
        rec = read_record(f, "at2", "g")
        out.append(TabulatedAcceleration(rec.times, rec.values, scale=9.80665, name=name))
    return out


def _peak_rss_mb() -> float:
    """The process's peak resident memory so far (MB; Linux ``ru_maxrss`` is in kB): an upper bound
    of any one case's memory, every case running in this process."""
    import resource

    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)


def three_d(quick: bool):
    """The 3-D fluids on the Example 3 annulus under both El Centro components."""
    from components.fluid.three_d import LinearFluid3D, NonlinearFluid3D

    rec = _elcentro()
    if rec is None:
        print("example3-3d: El Centro records not found in ../shared/data: skipped")
        return []
    motion = RigidBodyMotion(surge=rec[0], sway=rec[1])
    geo = AnnularTank(1.0, 2.0, 1.0, wall_height=1.6)
    dt = 0.01
    out = []
    spec = MeshSpec(20, 10, order=4, z_grading=3.0)
    lin = LinearFluid3D("fluid", geo, motion=motion, mesh=spec, harmonics=4)
    steps = 3000
    wt, _ = _run(lin, "outer", steps, dt)
    part = lin.parts["c1"]
    out.append(
        {
            "case": "example3-3d",
            "model": "linear-3d",
            "mesh": f"{spec.nx}x{spec.nz}",
            "order": 4,
            "harmonics": 4,
            "nodes": int(part.model.mesh.n_nodes),
            "dofs": int(part.model.asm.n_free) * 9,
            "steps": steps,
            "dt": dt,
            "wall_time_s": round(wt, 4),
            "max_error_rel_peak": None,
            "factorizations_per_step": 0.0,
            "iterations_per_solve": None,
            "process_peak_rss_mb": _peak_rss_mb(),
        }
    )
    coarse, shipped = MeshSpec(10, 5, order=4), MeshSpec(20, 10, order=4)
    # the default 3/2 rule in theta (3N + 1 angles), at N = 4 the aliased 2N + 1 angles for the cost, and
    # the shipped example3_elcentro_nonlinear resolution (20 x 10, N = 4, the element-end filter)
    cases = [(coarse, 2, "3/2", False), (coarse, 4, "3/2", False), (coarse, 4, "none", False)]
    cases += [] if quick else [(coarse, 8, "3/2", False), (shipped, 4, "3/2", True)]
    for spec, N, dealias, end_filter in cases:
        nl = NonlinearFluid3D(
            "fluid", geo, motion=motion, mesh=spec, harmonics=N, dealias=dealias, end_filter=end_filter
        )
        nl.max_stable_dt()  # the stability estimate, once, outside the timing
        steps = 100
        wt, _ = _run(nl, "outer", steps, dt)
        its = nl.model.iterations
        out.append(
            {
                "case": "example3-3d",
                "model": "nonlinear-3d",
                "mesh": f"{spec.nx}x{spec.nz}",
                "order": 4,
                "harmonics": N,
                "angles": int(nl.model.grid.M),
                "end_filter": end_filter,
                "nodes": int(nl.model.mesh.n_nodes),
                "dofs": int(np.count_nonzero(nl.model.free[:, 0])) * (2 * N + 1),
                "steps": steps,
                "dt": dt,
                "wall_time_s": round(wt, 4),
                "max_error_rel_peak": None,
                "factorizations_per_step": 0.0,
                "iterations_per_solve": float(np.mean(its)) if its else None,
                "process_peak_rss_mb": _peak_rss_mb(),
            }
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", metavar="FILE", help="write the records to FILE")
    ap.add_argument("--quick", action="store_true", help="default meshes only")
    ap.add_argument("--only-3d", action="store_true", help="the 3-D fluid records only")
    args = ap.parse_args(argv)
    meshes = [MeshSpec(40, 12)] if args.quick else [MeshSpec(40, 12), MeshSpec(80, 24), MeshSpec(160, 48)]
    if args.only_3d:
        records = three_d(args.quick)
    else:
        records = example1(meshes) + axisymmetric(args.quick) + example1_shipped() + shipped_scenario()
        records += scaling(args.quick)
        records += three_d(args.quick)
    print(
        f"{'case':<18} {'model':<10} {'mesh':>7} {'p':>2} {'nodes':>6} {'dofs':>6} {'steps':>6} {'wall s':>8} "
        f"{'steps/s':>9} {'error':>9} {'fact/step':>9} {'it/solve':>8}"
    )
    for r in records:
        err = "-" if r["max_error_rel_peak"] is None else f"{100 * r['max_error_rel_peak']:.3f}%"
        its = "-" if r["iterations_per_solve"] is None else f"{r['iterations_per_solve']:.2f}"
        print(
            f"{r['case']:<18} {r['model']:<10} {r['mesh']:>7} {r['order']:>2} {r['nodes']:>6} {r['dofs']:>6} "
            f"{r['steps']:>6} {r['wall_time_s']:>8.3f} {r['steps'] / r['wall_time_s']:>9.0f} {err:>9} "
            f"{r['factorizations_per_step']:>9.3f} {its:>8}"
        )
    for case, model in (
        ("example1", "linear"),
        ("example1", "nonlinear"),
        ("scaling", "nonlinear"),
        ("example3-3d", "nonlinear-3d"),
    ):
        rs = [r for r in records if r["case"] == case and r["model"] == model]
        if len(rs) >= 2:
            n = np.log([r["dofs"] for r in rs])
            c = np.log([r["wall_time_s"] / r["steps"] for r in rs])
            print(
                f"{case} {model}: cost per step ~ N^{np.polyfit(n, c, 1)[0]:.2f} "
                f"(N = unknowns, {rs[0]['dofs']}..{rs[-1]['dofs']})"
            )
    rss = [r["process_peak_rss_mb"] for r in records if "process_peak_rss_mb" in r]
    if rss:
        print(f"process peak resident memory after the 3-D cases: {max(rss):.0f} MB (an upper bound of each case's)")
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
