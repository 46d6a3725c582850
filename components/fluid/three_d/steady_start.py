"""``[fluid.initial_wave]``: start the 3-D fluid on a steady wave of the cylinder's first-mode pair
under harmonic surge (docs/fluid.md section 11.7).

Without damping the resonant transient from rest never settles on a steady state (docs/verification.md,
"The swirl study from rest"), so a swirl study starts where the weakly non-linear theory puts the
liquid and lets the 3-D model decide whether that state lasts: the planar or the swirling steady wave
of the cubic normal form of :func:`components.fluid.exact.cylinder_swirl_regimes` at the scenario's
forcing, to second order (:func:`components.fluid.exact.cylinder_forced_wave_start`), plus an optional
``J_1(k r)/J_1(k R) sin(theta)`` seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.special as ss

from components.excitation.motion import HarmonicMotion, RigidBodyMotion

from .. import exact
from ..geometry import CylindricalTank

__all__ = ["STATES", "SteadyWave", "steady_wave", "steady_wave_problems"]

#: ``initial_wave.state`` values
STATES = ("planar", "swirl")

#: h/R window around the internal resonance of the first mode with the second axisymmetric mode
#: (h/R near 1.0, where the normal form's coefficients are singular: docs/fluid.md section 11.3)
_RESONANT_DEPTHS = (0.95, 1.05)


@dataclass(frozen=True)
class SteadyWave:
    """A steady state of the normal form: ``A``, ``B`` (m) the wall amplitudes of ``J (A cos(theta -
    Omega t) + B cos(theta + Omega t))`` (planar: ``A = B``), ``ratio`` = ``Omega/omega_11``,
    ``growth`` its normal-form growth rate per forcing period (0: stable), ``regime`` the normal
    form's regime at this forcing, ``eta``/``psi`` the start (m, m^2/s) as functions of ``(r, theta)``
    with the seed included."""

    state: str
    ratio: float
    A: float
    B: float
    growth: float
    regime: str
    eta: object
    psi: object


def _surge(motion: RigidBodyMotion | None):
    return motion.surge if motion is not None and motion.has_surge else None


def steady_wave_problems(geometry, motion: RigidBodyMotion | None, wave: dict, gravity: float) -> list:
    """``[(key, reason)]``: why ``wave`` (the resolved ``[fluid.initial_wave]`` table) cannot start this
    tank (empty if it can)."""
    key = "fluid.initial_wave"
    if not isinstance(geometry, CylindricalTank):
        return [(key, 'the steady waves are those of an upright cylinder\'s first mode: use geometry = "cylinder"')]
    out = []
    surge = _surge(motion)
    ok = (
        isinstance(surge, HarmonicMotion)
        and surge.quantity == "displacement"
        and surge.function == "cos"
        and surge.phase == 0.0
        and surge.t_start == 0.0
    )
    if not ok:
        out.append(
            (
                "excitation.surge",
                "fluid.initial_wave needs the harmonic surge displacement x = X0 cos(omega t) from t = 0 "
                '(type = "harmonic", function = "cos", phase = 0, t_start = 0): the steady states are those of '
                "that forcing at t = 0",
            )
        )
    for dof in ("heave", "pitch", "sway", "roll"):
        if motion is not None and getattr(motion, f"has_{dof}"):
            out.append((f"excitation.{dof}", "fluid.initial_wave is a steady state of surge alone: drop " + dof))
    h_over_r = geometry.depth / geometry.radius
    if _RESONANT_DEPTHS[0] < h_over_r < _RESONANT_DEPTHS[1]:
        out.append(
            (
                "fluid.depth",
                f"h/R = {h_over_r:.3g} is within {_RESONANT_DEPTHS} of the internal resonance near h/R = 1.0, where "
                "the normal form of the steady waves does not hold (docs/fluid.md section 11.3)",
            )
        )
    if not out and wave["state"] == "swirl":
        x0_over_r, ratio = surge.amplitude / geometry.radius, _ratio(geometry, surge, gravity)
        if not exact.cylinder_swirl_steady_states(h_over_r, x0_over_r, ratio):
            regime = exact.cylinder_swirl_regimes(h_over_r, x0_over_r, [ratio])[0]
            out.append(
                (
                    "fluid.initial_wave.state",
                    f"the normal form has no swirling steady wave at Omega/omega_11 = {ratio:.4f} (regime "
                    f'{regime!r}): use state = "planar"',
                )
            )
    return out


def _ratio(geometry: CylindricalTank, surge: HarmonicMotion, gravity: float) -> float:
    k = float(ss.jnp_zeros(1, 1)[0]) / geometry.radius
    return surge.omega / math.sqrt(gravity * k * math.tanh(k * geometry.depth))


def steady_wave(geometry: CylindricalTank, motion: RigidBodyMotion, wave: dict, gravity: float) -> SteadyWave:
    """The start of ``wave`` (``state``, ``seed``), checked by :func:`steady_wave_problems`. Planar: the
    smallest planar steady wave (the branch that joins the linear response away from resonance);
    swirl: the least unstable swirling one (crest turning towards positive theta)."""
    surge = motion.surge
    R, h = geometry.radius, geometry.depth
    X0R, ratio = surge.amplitude / R, _ratio(geometry, surge, gravity)
    to_period = 2.0 * math.pi / ratio  # growth per unit omega_11 t -> per forcing period
    if wave["state"] == "planar":
        a, g = exact.cylinder_planar_steady_states(h / R, X0R, ratio)[0]
        A = B = a * R / 2.0
    else:
        A, B, g = min(exact.cylinder_swirl_steady_states(h / R, X0R, ratio), key=lambda s: s[2])
        A, B = A * R, B * R
    eta2, psi2 = exact.cylinder_forced_wave_start(R, h, A, B, g=gravity)
    xi = float(ss.jnp_zeros(1, 1)[0])
    seed = float(wave["seed"]) * (abs(A) + abs(B))

    def eta(r, theta):
        return eta2(r, theta) + seed * ss.jv(1, xi * np.asarray(r) / R) / ss.jv(1, xi) * np.sin(theta)

    return SteadyWave(
        state=wave["state"],
        ratio=ratio,
        A=A,
        B=B,
        growth=g * to_period,
        regime=exact.cylinder_swirl_regimes(h / R, X0R, [ratio])[0],
        eta=eta,
        psi=psi2,
    )
