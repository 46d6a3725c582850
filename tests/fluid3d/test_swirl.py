"""Steady-wave starts and the swirl study of the 3-D fluid (docs/fluid.md section 11.7,
docs/verification.md "Swirl on the 3-D model"): the normal form's steady states, the second-order
start of an elliptic first-mode wave, the ``[fluid.initial_wave]`` scenario key with its bad input,
and the 3-D model keeping a stable swirling wave."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.special as ss

from components.fluid import exact
from cosim.app.scenario import ScenarioError, build, load_scenario

R = 0.5
XI = float(ss.jnp_zeros(1, 1)[0])
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("ratio", [0.95, 0.99, 1.0, 1.003, 1.02])
def test_steady_states_are_fixed_points_of_the_normal_form(ratio):
    """Every planar and swirling state returned is a zero of the normal form's flow (to round-off of
    the cubic's roots) and its stability is that of the flow's Jacobian; a swirl state has A != B."""
    c1, c2, F, flow, growth = exact._swirl_normal_form(1.5, 0.002)
    nu = ratio - 1.0
    for a, g in exact.cylinder_planar_steady_states(1.5, 0.002, ratio):
        assert np.max(np.abs(flow(np.array([a / 2, 0.0, a / 2, 0.0]), nu))) < 1e-12
        assert g == pytest.approx(max(0.0, growth(a / 2, a / 2, nu)), abs=1e-12)
    for A, B, g in exact.cylinder_swirl_steady_states(1.5, 0.002, ratio):
        assert A > B and abs(A - B) > 1e-6
        assert np.max(np.abs(flow(np.array([A, 0.0, B, 0.0]), nu))) < 1e-12
        assert g == pytest.approx(max(0.0, growth(A, B, nu)), abs=1e-9)


def test_swirl_exists_only_where_the_regimes_say_so():
    """A stable swirling state exists exactly in the "swirl" and "planar or swirl" regimes."""
    for ratio in np.arange(0.95, 1.04, 0.0025):
        regime = exact.cylinder_swirl_regimes(1.5, 0.002, [ratio])[0]
        stable = any(g == 0.0 for _A, _B, g in exact.cylinder_swirl_steady_states(1.5, 0.002, ratio))
        assert stable == (regime in ("swirl", "planar or swirl")), (ratio, regime)


def test_the_elliptic_start_contains_the_standing_wave_at_rest():
    """``cylinder_forced_wave_start`` with A = B is the standing wave at rest of
    ``cylinder_standing_wave_start`` (elevation to round-off, potential zero: the instant of rest),
    which was checked against the 3-D model and closed forms; with B = 0 it is the swirling start
    (``cylinder_swirling_wave_start`` is that call), whose rotation rate the 3-D model reproduces
    (tests/fluid3d/test_nonlinear3d_stokes.py)."""
    depth, a = 1.5 * R, 0.05
    r = np.linspace(0.0, R, 9)[:, None]
    th = np.linspace(0.0, 2 * math.pi, 13)[None, :]
    eta, psi = exact.cylinder_forced_wave_start(R, depth, a / 2, a / 2)
    assert np.max(np.abs(eta(r, th) - exact.cylinder_standing_wave_start(R, depth, a)(r, th))) < 1e-12
    assert np.max(np.abs(psi(r, th))) < 1e-12
    with pytest.raises(ValueError, match="A \\+ B"):
        exact.cylinder_forced_wave_start(R, depth, a, -a)


SWIRL = (ROOT / "scenarios" / "swirl_cylinder_nonlinear_3d.toml").read_text()


def _scenario(tmp_path, text):
    p = tmp_path / "swirl.toml"
    p.write_text(text.replace('output = "../results/swirl_cylinder_nonlinear_3d.h5"', 'output = "swirl.h5"'))
    return p


def test_the_shipped_swirl_scenario_starts_on_the_stable_swirling_wave(tmp_path):
    """The shipped scenario builds its start from the normal form: X0/R = 0.001, Omega/omega_11 = 1.0
    (regime "swirl"), the stable swirling wave; the fluid's first surface amplitudes at t = 0 are (A +
    B) J on cos(theta) and zero on sin(theta) (the start's instant), its potential (g/omega)(A - B) J on
    sin(theta)."""
    sc = load_scenario(_scenario(tmp_path, SWIRL))
    fluid = next(c for c in build(sc).master.components if c.name == "fluid")
    wave = fluid.initial_wave
    assert wave.state == "swirl" and wave.regime == "swirl" and wave.growth == 0.0
    assert wave.ratio == pytest.approx(1.0, abs=1e-5)
    A, B, _g = min(exact.cylinder_swirl_steady_states(1.5, 0.001, wave.ratio), key=lambda s: s[2])
    assert (wave.A, wave.B) == pytest.approx((A * R, B * R), rel=1e-12)
    fluid.initialize(0.0)
    r, amps = fluid.surface_amplitudes()
    J = ss.jv(1, XI * r / R) / ss.jv(1, XI)
    # harmonic 1 is the first order alone (the second order lives in harmonics 0 and 2); 2e-6 of it
    # measured, in the axis elements, whose harmonic-1 space is the regular one (docs/fluid.md 11.1)
    assert np.max(np.abs(amps[:, 1] - (wave.A + wave.B) * J)) < 1e-5 * abs(wave.A + wave.B)
    assert np.max(np.abs(amps[:, 2])) < 1e-12


def _first_harmonics(path, omega):
    """Per forcing period: the (cos, sin) amplitudes (m) of ``eta`` at the wall at 0 and 90 degrees,
    least squares on ``1, cos, sin`` of ``Omega t`` and ``2 Omega t``."""
    import h5py

    with h5py.File(path, "r") as f:
        t = f["time"][:]
        e0 = f["monitors/fluid.eta_wall_outer"][:]
        e90 = f["monitors/fluid.eta_wall_outer_90"][:]
    period = 2.0 * math.pi / omega
    rows = []
    for k in range(int(t[-1] / period + 1e-6)):
        s = (t >= k * period - 1e-9) & (t <= (k + 1) * period + 1e-9)
        w = omega * t[s]
        M = np.c_[np.ones_like(w), np.cos(w), np.sin(w), np.cos(2 * w), np.sin(2 * w)]
        c0 = np.linalg.lstsq(M, e0[s], rcond=None)[0]
        c90 = np.linalg.lstsq(M, e90[s], rcond=None)[0]
        rows.append((c0[1], c0[2], c90[1], c90[2]))
    return np.array(rows)


def _swirl_deviation(tmp_path, periods):
    """Run the shipped scenario for ``periods`` forcing periods and compare its first harmonics with
    the normal form's steady swirl, ``(A + B) cos(Omega t)`` at 0 degrees and ``(A - B) sin(Omega t)``
    at 90 degrees (the crest running towards +theta, locked to the forcing): the largest relative
    amplitude deviation over the periods and the largest phase (rad) of either part against the
    forcing's (a free rotation, or a state the model does not keep, drifts in phase)."""
    from cosim.app.runner import run

    steps = 40 * periods
    text = SWIRL.replace("t_end = 41.984", f"t_end = {steps * 0.02624:.5f}")
    assert text != SWIRL
    res = run(load_scenario(_scenario(tmp_path, text)), tmp_path / "swirl.h5", progress=False)
    assert res.ok and res.steps == steps, res.message
    A, B, _g = exact.cylinder_swirl_steady_states(1.5, 0.001, 1.0)[0]
    h = _first_harmonics(tmp_path / "swirl.h5", 5.98638)
    assert len(h) == periods
    amplitude = max(np.max(np.abs(h[:, 0] / ((A + B) * R) - 1.0)), np.max(np.abs(h[:, 3] / ((A - B) * R) - 1.0)))
    phase = max(np.max(np.abs(np.arctan2(h[:, 1], h[:, 0]))), np.max(np.abs(np.arctan2(-h[:, 2], h[:, 3]))))
    return amplitude, phase


def test_the_3d_model_keeps_the_stable_swirling_wave_8_periods(tmp_path):
    """The shipped swirl scenario, 8 forcing periods: the first-harmonic wall amplitudes stay within 3 %
    of the normal form's steady swirl and their phases within 0.03 rad of the forcing's (measured:
    1.2 % / 1.4 % and 0.010 rad; the normal form is exact to third order in the amplitude, k a about
    0.2 here, so a few per cent is its own error; a planar wave, the unstable alternative, has no
    90-degree part at all, and a swirl the model does not keep drifts in phase)."""
    amplitude, phase = _swirl_deviation(tmp_path, 8)
    assert amplitude < 0.03 and phase < 0.03, (amplitude, phase)


@pytest.mark.slow
def test_the_3d_model_keeps_the_stable_swirling_wave_40_periods(tmp_path):
    """The whole shipped run (40 periods, about 65 s): within 4.5 % and 0.07 rad (measured 3.1 % at 0
    degrees, 1.4 % at 90, phases 0.050 / 0.038 rad, drifting slowly; docs/verification.md "Swirl on
    the 3-D model" for the finer mesh)."""
    amplitude, phase = _swirl_deviation(tmp_path, 40)
    assert amplitude < 0.045 and phase < 0.07, (amplitude, phase)


@pytest.mark.parametrize(
    "pairs, key, reason",
    [
        ([('geometry = "cylinder"\nradius = 0.5', 'geometry = "annulus"\ninner_radius = 0.1\nouter_radius = 0.5')],
         "fluid.initial_wave", r"upright cylinder"),
        ([('function = "cos"', 'function = "sin"')], "excitation.surge", r"X0 cos\(omega t\)"),
        ([("depth = 0.75", "depth = 0.2"), ("omega = 5.98638", "omega = 4.76")], "fluid.initial_wave.state",
         r"no swirling steady wave.*planar only"),
        ([("depth = 0.75", "depth = 0.5")], "fluid.depth", r"internal resonance"),
        ([('state = "swirl"', 'state = "spiral"')], "fluid.initial_wave.state", r"must be one of"),
        ([('state = "swirl"', 'state = "planar", seed = 2.0')], "fluid.initial_wave.seed", r"<= 1"),
    ],
)  # fmt: skip
def test_bad_initial_wave_names_the_key(tmp_path, pairs, key, reason):
    """Exit 2 naming the key: a steady wave of a cylinder under cos surge from t = 0 only, and a
    swirl start only where the normal form has a swirling wave (h/R = 0.4, hardening: none near
    resonance)."""
    text = SWIRL
    for old, new in pairs:
        assert old in text
        text = text.replace(old, new)
    path = _scenario(tmp_path, text)
    with pytest.raises(ScenarioError) as e:
        build(load_scenario(path))
    assert any(k == key and re.search(reason, r) for k, r in e.value.problems), e.value.problems
    r = subprocess.run([sys.executable, "-m", "cosim", "validate", str(path)], capture_output=True, text=True)
    assert r.returncode == 2 and key in (r.stdout + r.stderr), (r.stdout, r.stderr)


@pytest.mark.slow
def test_the_planar_wave_turns_towards_swirl_at_the_normal_forms_rate(tmp_path):
    """X0/R = 0.001, Omega/omega_11 = 1.003 (regime "swirl": the planar wave unstable), the shipped
    scenario's resolution, started on the normal form's planar wave with a 1e-3 sin(theta) seed, 80
    periods (about 105 s): the seed's first-harmonic amplitude at 90 degrees grows exponentially at the
    normal form's rate, 0.0333 per period, within 10 % (measured 0.0329 over periods 20-80; the seed
    beats with the start's transient over the first 20), and the planar wave keeps the normal form's
    amplitude within 3 % (measured 55.0-56.0 mm against 55.4 mm)."""
    from cosim.app.runner import run

    ratio = 1.003
    omega = ratio * 5.98638
    period = 2.0 * math.pi / omega
    dt = round(period / 40, 8)
    text = SWIRL.replace("omega = 5.98638", f"omega = {omega:.6f}").replace("dt = 0.02624", f"dt = {dt}")
    text = text.replace("t_end = 41.984", f"t_end = {3200 * dt:.8f}")
    text = text.replace('state = "swirl"', 'state = "planar", seed = 0.001')
    res = run(load_scenario(_scenario(tmp_path, text)), tmp_path / "swirl.h5", progress=False)
    assert res.ok and res.steps == 3200, res.message
    (a, growth), *_ = exact.cylinder_planar_steady_states(1.5, 0.001, ratio)
    expected = growth * 2.0 * math.pi / ratio  # per forcing period (growth is per radian of omega_11 t)
    h = _first_harmonics(tmp_path / "swirl.h5", omega)
    assert len(h) == 80
    planar = np.hypot(h[:, 0], h[:, 1])
    assert np.max(np.abs(planar / abs(a * R) - 1.0)) < 0.03
    seed = np.hypot(h[:, 2], h[:, 3])
    k = np.arange(80)
    measured = np.polyfit(k[20:], np.log(seed[20:]), 1)[0]
    assert measured == pytest.approx(expected, rel=0.10)
