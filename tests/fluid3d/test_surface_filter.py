"""The top-mode surface filter of the non-linear 3-D fluid (docs/fluid.md section 11.3,
``fluid.surface_filter``): what it removes, what it keeps (small-amplitude response, volume),
and its convergence with the meridian resolution."""

from __future__ import annotations

import numpy as np
import pytest

from components.excitation.motion import HarmonicMotion, RigidBodyMotion
from components.fluid import AnnularTank, CylindricalTank, MeshSpec
from components.fluid.three_d import NonlinearFluid3D
from components.fluid.three_d.nonlinear import top_mode_matrix

MESH = MeshSpec(nx=6, nz=3, order=4, x_grading=1.5, z_grading=3.0)


def _annulus_wave(r, th):
    """A surface of harmonics 0, 1 and 2 on the annulus 1 m / 2 m (2 % of the depth)."""
    return 0.02 * (np.cos(np.pi * (r - 1.0)) * (1 + np.cos(th)) + 0.5 * (r - 1.5) * np.sin(2 * th))


def _wall_history(f, steps, dt):
    """``eta_wall_outer`` after each of ``steps`` steps of ``dt`` from t = 0."""
    f.initialize(0.0)
    out = []
    for k in range(steps):
        f.step(k * dt, dt)
        out.append(f.monitors()["eta_wall_outer"])
    return np.array(out)


@pytest.mark.parametrize("p", [2, 3, 4])
def test_top_mode_matrix_removes_the_top_legendre_mode_only(p):
    """``D = I - I_(p-1)`` vanishes on every polynomial of degree < p on an element (exact), is zero at
    the element ends and maps the top Legendre mode ``L_p`` of an element to itself minus its
    interpolant: applied twice it is D again (a projection), so a filter of strength 1 removes the
    top mode and nothing else."""
    from components.fluid.elements import gauss_lobatto_points

    E = 3
    D = top_mode_matrix(p, E)
    x = gauss_lobatto_points(p)
    for e in range(E):
        sl = slice(p * e, p * e + p + 1)
        for k in range(p):  # degree < p: untouched
            f = np.zeros(p * E + 1)
            f[sl] = x**k  # the element's rows see only its own nodes
            assert np.max(np.abs((D @ f)[sl])) < 1e-12
    assert np.all(D[::p] == 0.0)  # element ends
    assert np.max(np.abs(D @ D - D)) < 1e-12
    assert np.max(np.abs(top_mode_matrix(1, E))) == 0.0


def test_small_amplitude_run_unchanged_and_volume_kept():
    """(a) Surge 1 mm/s^2 sin(4 t), 1 s, Example 5's cylinder (6 x 3 of order 4, N = 4, dt = 0.02 s): the
    wall elevation with the filter at 0.01 differs from the unfiltered run by 5.9e-5 of the peak
    (tolerance 1e-4: the filter takes 1 % of the top mode per step, of a field whose top mode is a
    small part; 0.02 gives 1.1e-4, 0.1 gives 4.2e-4). (b) A free surface of harmonics 0, 1, 2 at 2 % of
    the depth in the annulus with the filter at 0.1: the volume stays at round-off (the c0 change put
    back as a level; measured 1e-17, tolerance 1e-13)."""
    mot = RigidBodyMotion(surge=HarmonicMotion(0.001, 4.0, quantity="acceleration"))
    runs = []
    for s in (0.0, 0.01):
        f = NonlinearFluid3D("n", CylindricalTank(0.508, 0.508), motion=mot, mesh=MESH, harmonics=4, surface_filter=s)
        runs.append(_wall_history(f, 50, 0.02))
    assert np.max(np.abs(runs[0] - runs[1])) < 1e-4 * np.max(np.abs(runs[0]))

    f = NonlinearFluid3D(
        "n", AnnularTank(1.0, 2.0, 1.0), mesh=MESH, harmonics=3, initial_elevation=_annulus_wave, surface_filter=0.1
    )
    f.initialize(0.0)
    v0 = f.monitors()["volume_error"]
    for k in range(25):
        f.step(k * 0.02, 0.02)
    assert abs(f.monitors()["volume_error"] - v0) < 1e-13


def test_bad_strength():
    with pytest.raises(ValueError, match="surface_filter"):
        NonlinearFluid3D("n", CylindricalTank(0.5, 0.5), mesh=MESH, surface_filter=1.5)


@pytest.mark.slow
def test_energy_drift_and_history_converge_with_the_meridian_mesh():
    """(c), (d): the free first n = 1 mode at 5 % of R (R = 0.5 m, h = 0.75 m), three periods at 60 steps
    per period, N = 4, order 4, on 6 x 3 and 12 x 3, with and without the filter at 0.02. Measured: energy
    after three periods -3.42e-6 / -3.43e-6 (unfiltered), -3.45e-6 / -3.43e-6 (filtered): the filter's
    share of the drift (2.9e-8 on 6 x 3) vanishes on the finer mesh (3e-10), and the drift is that of the
    unfiltered model (RK4 and the circumferential truncation). The wall elevation of the two meshes agrees
    to 6.1e-6 of the peak unfiltered and 3.2e-6 filtered. Tolerances: the filter's share below 1e-7 and
    smaller on the finer mesh; meshes within 2e-5 of the peak."""
    import math

    import scipy.special as ss

    R, h = 0.5, 0.75
    xi = ss.jnp_zeros(1, 1)[0]
    T = 2 * math.pi / math.sqrt(9.81 * xi / R * math.tanh(xi * h / R))

    def eta0(r, th):
        return 0.05 * R * ss.jv(1, xi * r / R) / ss.jv(1, xi) * np.cos(th)

    drift, hist = {}, {}
    for nx in (6, 12):
        for s in (0.0, 0.02):
            mesh = MeshSpec(nx=nx, nz=3, order=4, x_grading=1.5, z_grading=3.0)
            f = NonlinearFluid3D(
                "n",
                CylindricalTank(R, h, wall_height=1.5),
                mesh=mesh,
                harmonics=4,
                surface_filter=s,
                initial_elevation=eta0,
            )
            f.initialize(0.0)
            e0, v0 = f.monitors()["energy"], f.monitors()["volume_error"]
            dt = T / 60
            w = []
            for k in range(180):
                f.step(k * dt, dt)
                w.append(f.monitors()["eta_wall_outer"])
            assert abs(f.monitors()["volume_error"] - v0) < 1e-13
            drift[nx, s] = f.monitors()["energy"] / e0 - 1.0
            hist[nx, s] = np.array(w)
    share = {nx: abs(drift[nx, 0.02] - drift[nx, 0.0]) for nx in (6, 12)}
    assert share[6] < 1e-7 and share[12] < share[6]
    for s in (0.0, 0.02):
        assert np.max(np.abs(hist[6, s] - hist[12, s])) < 2e-5 * np.max(np.abs(hist[12, s]))


def test_end_filter_small_amplitude_unchanged_and_volume_kept():
    """The element-end filter (``end_filter``, docs/fluid.md section 11.3): (a) the free first n = 1 mode
    at 1 % of R (R = 0.5 m, h = 0.75 m, 6 x 3 of order 4, N = 4, 60 steps per period, two periods): the
    wall elevation differs from the unfiltered run by 2.8e-6 of the peak (tolerance 1e-4); (b) the
    annulus surface of harmonics 0, 1, 2 at 2 % of the depth keeps its volume to round-off (tolerance
    1e-13)."""
    import math

    import scipy.special as ss

    R, h = 0.5, 0.75
    xi = ss.jnp_zeros(1, 1)[0]
    T = 2 * math.pi / math.sqrt(9.81 * xi / R * math.tanh(xi * h / R))
    runs = []
    for ef in (False, True):
        f = NonlinearFluid3D(
            "n",
            CylindricalTank(R, h, wall_height=1.5),
            mesh=MESH,
            harmonics=4,
            end_filter=ef,
            initial_elevation=lambda r, th: 0.01 * R * ss.jv(1, xi * r / R) / ss.jv(1, xi) * np.cos(th),
        )
        runs.append(_wall_history(f, 120, T / 60))
    assert np.max(np.abs(runs[0] - runs[1])) < 1e-4 * np.max(np.abs(runs[0]))

    f = NonlinearFluid3D(
        "n", AnnularTank(1.0, 2.0, 1.0), mesh=MESH, harmonics=3, initial_elevation=_annulus_wave, end_filter=True
    )
    f.initialize(0.0)
    v0 = f.monitors()["volume_error"]
    for k in range(25):
        f.step(k * 0.02, 0.02)
    assert abs(f.monitors()["volume_error"] - v0) < 1e-13
    with pytest.raises(ValueError, match="end_filter"):
        NonlinearFluid3D("n", CylindricalTank(0.5, 0.5), mesh=MESH, end_filter="yes")
