"""Analytical references for the tests and benchmarks (docs/fluid.md section 8).

All are linear potential-flow solutions in the tank frame (relative
elevation), except :func:`standing_wave_frequency` and
:func:`second_order_standing_wave` (Tadjbakhsh and Keller 1960) and the
cylinder's second- and third-order standing wave
(:func:`cylinder_second_order_modes`,
:func:`cylinder_standing_wave_frequency_coefficient`: our own Stokes
expansion, checked against Tadjbakhsh and Keller on the rectangle). Each modal
solution is a sum over sloshing modes ``eta_m(t)`` of

    eta_m'' + omega_m^2 eta_m = -(omega_m^2 / g) * F_m(t),

started from rest, with the forcing ``F_m`` the projection of the tank-frame
body-force potential on the mode; responses are exact for harmonic forcing
(closed form) and for piecewise-linear forcing records (exact recurrence).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.integrate as si
import scipy.optimize as so
import scipy.special as ss

__all__ = [
    "rectangular_frequencies",
    "rectangular_surge_response",
    "rectangular_pitch_response",
    "rectangular_pitch_response_sampled",
    "cylinder_roots",
    "cylinder_frequencies",
    "annulus_roots",
    "annulus_frequencies",
    "axisymmetric_surge_response",
    "lateral_modes",
    "oscillator_harmonic",
    "sdof_piecewise_linear",
    "standing_wave_frequency_coefficient",
    "standing_wave_frequency",
    "second_order_standing_wave",
    "cylinder_second_order_modes",
    "cylinder_second_order_standing_wave",
    "critical_depth",
    "cylinder_standing_wave_frequency_coefficient",
    "cylinder_critical_depth",
    "cylinder_standing_wave_start",
    "cylinder_swirling_wave_frequency_coefficient",
    "cylinder_swirling_wave_start",
    "cylinder_swirl_regimes",
    "cylinder_planar_steady_states",
    "mathieu_growth_rate",
]


# ----------------------------------------------------------------------------- oscillators
def oscillator_harmonic(omega_n: float, amp: float, omega: float, phase: float, t: np.ndarray) -> np.ndarray:
    """Solution of ``x'' + omega_n^2 x = amp cos(omega t + phase)`` with ``x(0) = x'(0) = 0``."""
    t = np.asarray(t, dtype=float)
    d = omega_n**2 - omega**2
    if abs(d) < 1e-12 * omega_n**2:
        raise ValueError("resonant forcing: omega equals a natural frequency")
    c = -amp * math.cos(phase) / d
    s = amp * omega * math.sin(phase) / (omega_n * d)
    return amp * np.cos(omega * t + phase) / d + c * np.cos(omega_n * t) + s * np.sin(omega_n * t)


def sdof_piecewise_linear(
    omega_n, times: np.ndarray, force: np.ndarray, *, damping: float = 0.0, velocity: bool = False
):
    """Exact response from rest of ``x'' + 2 zeta omega_n x' + omega_n^2 x = f(t)``
    (``zeta = damping``, ``0 <= zeta < 1``) for ``f`` piecewise linear between
    the samples ``(times, force)``, at the samples: each interval integrated in
    closed form (Nigam and Jennings 1969), so the only error is round-off,
    whatever the sample spacing. Units: ``omega_n`` rad/s, ``f`` per unit mass
    (m/s^2 for a base acceleration); ``x`` in m.

    ``omega_n`` may be an array of frequencies (then ``force`` is
    ``(len(times), len(omega_n))`` -- or ``(len(times),)``, shared -- and so is
    the result). Returns ``x``, or ``(x, x')`` with ``velocity=True``. The one
    exact integrator of the code: the modal solutions of this module and the
    response spectra of records use it."""
    t = np.asarray(times, dtype=float)
    wn = np.asarray(omega_n, dtype=float)
    f = np.asarray(force, dtype=float)
    if f.ndim == 1 and wn.ndim == 1:
        f = np.broadcast_to(f[:, None], (t.size, wn.size))
    zeta = float(damping)
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"damping must be in [0, 1) (fraction of critical), got {damping!r}")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("times must increase strictly")
    if np.any(wn <= 0.0):
        raise ValueError("omega_n must be positive")
    w2 = wn**2
    sigma = zeta * wn
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    x = np.zeros(f.shape)
    v_out = np.zeros(f.shape)
    xi = np.zeros(wn.shape)
    v = np.zeros(wn.shape)
    for k in range(t.size - 1):
        h = t[k + 1] - t[k]
        f0, f1 = f[k], f[k + 1]
        slope = (f1 - f0) / h
        # particular solution (f0 + slope tau)/w2 - 2 zeta slope/w^3, plus e^(-sigma tau)(a cos + b sin)(wd tau)
        shift = 2.0 * zeta * slope / (w2 * wn)
        a = xi - f0 / w2 + shift
        b = (v - slope / w2 + sigma * a) / wd
        decay = np.exp(-sigma * h)
        c, s = np.cos(wd * h), np.sin(wd * h)
        xi = f1 / w2 - shift + decay * (a * c + b * s)
        v = slope / w2 + decay * ((wd * b - sigma * a) * c - (wd * a + sigma * b) * s)
        x[k + 1] = xi
        v_out[k + 1] = v
    return (x, v_out) if velocity else x


# ----------------------------------------------------------------------------- rectangle
def rectangular_frequencies(width: float, depth: float, count: int, g: float = 9.81) -> np.ndarray:
    """``omega_n = sqrt(g k_n tanh(k_n h))``, ``k_n = n pi / L``, n = 1..count (rad/s)."""
    k = np.arange(1, count + 1) * math.pi / width
    return np.sqrt(g * k * np.tanh(k * depth))


def _rect_modes(width, depth, n_modes, g):
    n = np.arange(1, 2 * n_modes, 2)  # odd modes only are forced antisymmetrically
    k = n * math.pi / width
    w = np.sqrt(g * k * np.tanh(k * depth))
    c = -4.0 * width / (n * math.pi) ** 2  # x = sum c_n cos(k_n (x + L/2)) on [-L/2, L/2]
    return n, k, w, c


def rectangular_surge_response(
    width: float,
    depth: float,
    t: np.ndarray,
    x: float,
    *,
    harmonic: tuple[float, float, float] | None = None,
    record: tuple[np.ndarray, np.ndarray] | None = None,
    n_modes: int = 400,
    g: float = 9.81,
) -> np.ndarray:
    """Relative free-surface elevation at ``x`` (m, tank centre at 0) of a
    rectangular tank whose surge acceleration is ``a(t) = A cos(w t + phase)``
    (``harmonic=(A, w, phase)``) or a piecewise-linear record
    (``record=(times, a)``, evaluated at its samples; ``t`` ignored), from rest.

    ``eta = sum_n eta_n(t) cos(k_n (x + L/2))``, odd ``n``, with
    ``eta_n'' + w_n^2 eta_n = -(w_n^2/g) c_n a(t)``, ``c_n = -4L/(n pi)^2``.
    """
    n, k, w, c = _rect_modes(width, depth, n_modes, g)
    shape = np.cos(k * (x + 0.5 * width))
    if harmonic is not None:
        A, om, ph = harmonic
        t = np.asarray(t, dtype=float)
        # the quasi-static part -(c_n A/g) cos(w t + ph) of every mode sums to the
        # tilted surface -(A/g) x cos(w t + ph) in closed form; what is left decays fast
        out = -(A / g) * x * np.cos(om * t + ph)
        for wn, cn, sn in zip(w, c, shape, strict=True):
            out += sn * (oscillator_harmonic(wn, -(wn**2 / g) * cn * A, om, ph, t) + (cn * A / g) * np.cos(om * t + ph))
        return out
    if record is not None:
        times, acc = record
        force = -(w**2 / g) * c * np.asarray(acc, dtype=float)[:, None]
        return sdof_piecewise_linear(w, times, force) @ shape
    raise ValueError("give harmonic=(A, w, phase) or record=(times, a)")


def rectangular_pitch_response(
    width: float,
    depth: float,
    t: np.ndarray,
    x: float,
    amplitude: float,
    omega: float,
    *,
    phase: float = 0.0,
    pivot_z: float = 0.0,
    start: str = "flat",
    n_modes: int = 400,
    g: float = 9.81,
) -> np.ndarray:
    """Linear relative elevation at ``x`` for pitch ``theta = amplitude cos(omega t + phase)``
    about ``(0, pivot_z)`` (the paper's eq. 28 for ``phase = 0``), from ``psi = 0``
    with the surface ``start = "flat"`` in the tank frame (``eta = 0``, the
    paper's) or ``"level"`` (``eta = -theta(0) x``: the liquid at rest in the
    tilted tank). Both starts have the kinematic rate ``eta_t = -theta'(0) x``.

    Tank-frame linear theory: with the Stokes-Joukowski potential of the
    rectangle, ``Psi(x, h) = -x (h - z_p) + sum 2 c_n tanh(k_n h/2)/k_n cos(k_n(x+L/2))
    + const``, each odd mode obeys
    ``eta_n'' + w_n^2 eta_n = -(w_n^2/g) c_n (g theta + theta'' D_n)`` with
    ``D_n = 2 tanh(k_n h/2)/k_n - (h - z_p)``.
    """
    _check_start(start)
    n, k, w, c = _rect_modes(width, depth, n_modes, g)
    shape = np.cos(k * (x + 0.5 * width))
    t = np.asarray(t, dtype=float)
    out = np.zeros(t.size)
    theta0 = amplitude * math.cos(phase)
    rate0 = -amplitude * omega * math.sin(phase)
    for kn, wn, cn, sn in zip(k, w, c, shape, strict=True):
        dn = 2.0 * math.tanh(0.5 * kn * depth) / kn - (depth - pivot_z)
        amp = -(wn**2 / g) * cn * amplitude * (g - omega**2 * dn)
        out += sn * (oscillator_harmonic(wn, amp, omega, phase, t) + _free_start(wn, cn, theta0, rate0, start, t))
    return out


def _check_start(start: str) -> None:
    if start not in ("flat", "level"):
        raise ValueError(f"start must be 'flat' or 'level', got {start!r}")


def _free_start(wn, cn, theta0, rate0, start, t):
    """Free oscillation of mode ``n`` (``x = sum c_n cos(...)``) from the start's
    initial values: ``eta_n(0) = -c_n theta0`` (level) or 0 (flat),
    ``eta_n'(0) = -c_n theta'(0)`` (the frame rotation's kinematic rate)."""
    e0 = -cn * theta0 if start == "level" else 0.0
    return e0 * np.cos(wn * t) - cn * rate0 * np.sin(wn * t) / wn


def rectangular_pitch_response_sampled(
    width: float,
    depth: float,
    x: float,
    times: np.ndarray,
    theta: np.ndarray,
    theta_ddot: np.ndarray,
    *,
    pivot_z: float = 0.0,
    start: str = "flat",
    n_modes: int = 400,
    g: float = 9.81,
) -> np.ndarray:
    """As :func:`rectangular_pitch_response` for an arbitrary pitch history
    sampled at ``times`` (angle ``theta`` and acceleration ``theta_ddot``), the
    modal forcing taken piecewise linear between the samples (each mode
    integrated exactly over each interval, Nigam-Jennings); from ``psi = 0``
    with ``eta = 0`` (``start="flat"``) or ``eta = -theta(0) x`` (``"level"``)
    and a pitch rate starting at zero."""
    _check_start(start)
    n, k, w, c = _rect_modes(width, depth, n_modes, g)
    theta = np.asarray(theta, dtype=float)[:, None]
    theta_ddot = np.asarray(theta_ddot, dtype=float)[:, None]
    dn = 2.0 * np.tanh(0.5 * k * depth) / k - (depth - pivot_z)
    force = -(w**2 / g) * c * (g * theta + theta_ddot * dn)
    resp = sdof_piecewise_linear(w, times, force)
    t = np.asarray(times, dtype=float)[:, None] - float(times[0])
    resp = resp + _free_start(w[None, :], c[None, :], float(theta[0, 0]), 0.0, start, t)
    return resp @ np.cos(k * (x + 0.5 * width))


# ----------------------------------------------------------------------------- cylinder / annulus
def cylinder_roots(count: int, n: int = 1) -> np.ndarray:
    """Roots ``xi_m`` of ``J_n'(xi) = 0`` (n = 1: 1.8412, 5.3314, 8.5363, ...)."""
    return ss.jnp_zeros(n, count)


def cylinder_frequencies(radius: float, depth: float, count: int, n: int = 1, g: float = 9.81) -> np.ndarray:
    """``omega_m^2 = (g xi_m / R) tanh(xi_m h / R)`` (rad/s)."""
    xi = cylinder_roots(count, n)
    return np.sqrt(g * xi / radius * np.tanh(xi * depth / radius))


def _annulus_det(k, a, b, n):
    return ss.jvp(n, k * a) * ss.yvp(n, k * b) - ss.jvp(n, k * b) * ss.yvp(n, k * a)


def annulus_roots(inner: float, outer: float, count: int, n: int = 1) -> np.ndarray:
    """Wavenumbers ``k_m`` (1/m) with ``J_n'(k a) Y_n'(k b) - J_n'(k b) Y_n'(k a) = 0``."""
    roots = []
    kmax = (count + 2) * math.pi / (outer - inner) + 10.0 / outer
    grid = np.linspace(1e-6, kmax, 20000)
    vals = _annulus_det(grid, inner, outer, n)
    for i in range(grid.size - 1):
        if vals[i] == 0.0 or vals[i] * vals[i + 1] < 0:
            roots.append(so.brentq(_annulus_det, grid[i], grid[i + 1], args=(inner, outer, n), xtol=1e-14))
            if len(roots) == count:
                break
    if len(roots) < count:
        raise RuntimeError("annulus_roots: not enough roots found")
    return np.array(roots)


def annulus_frequencies(
    inner: float, outer: float, depth: float, count: int, n: int = 1, g: float = 9.81
) -> np.ndarray:
    k = annulus_roots(inner, outer, count, n)
    return np.sqrt(g * k * np.tanh(k * depth))


def _radial_modes(geometry_kind: str, a: float, b: float, count: int, n: int):
    """Wavenumbers and radial shape functions ``C_m(r) = alpha J_n(k r) + beta Y_n(k r)``
    of the n-th harmonic (``C_m'(a) = C_m'(b) = 0``); also returns ``(alpha, beta)``."""
    if geometry_kind == "cylinder":
        k = cylinder_roots(count, n) / b
        alpha, beta = np.ones(count), np.zeros(count)
    else:
        k = annulus_roots(a, b, count, n)
        alpha, beta = ss.yvp(n, k * a), -ss.jvp(n, k * a)
    funcs = [
        (lambda r, kk=kk, al=al, be=be: al * ss.jv(n, kk * r) + (be * ss.yv(n, kk * r) if be else 0.0))
        for kk, al, be in zip(k, alpha, beta, strict=True)
    ]
    return k, funcs, (alpha, beta)


def _radial_factors(k, alpha, beta, a: float, b: float) -> np.ndarray:
    """``c_m = int r^2 C_m dr / int r C_m^2 dr`` (n = 1) in closed form: ``int r^2 Z_1(k r) dr =
    r^2 Z_2(k r)/k`` for any cylinder function ``Z``, and Lommel's integral with
    ``C_m' = 0`` at both ends, ``int r C_m^2 dr = [(r^2 - 1/k^2) C_m(r)^2 / 2]_a^b``."""

    def z(order, r):
        out = alpha * ss.jv(order, k * r)
        return out + (beta * ss.yv(order, k * r) if r > 0.0 else 0.0)

    num = b * b * z(2, b) / k - (a * a * z(2, a) / k if a > 0.0 else 0.0)
    den = 0.5 * ((b * b - 1.0 / k**2) * z(1, b) ** 2 - ((a * a - 1.0 / k**2) * z(1, a) ** 2 if a > 0.0 else 0.0))
    return num / den


def lateral_modes(kind: str, inner: float, outer: float, depth: float, count: int, g: float = 9.81):
    """The sloshing modes a lateral (surge or pitch) excitation drives, for the
    rectangle (``kind="rectangle"``, width ``outer - inner`` centred on 0: all
    modes ``n = 1..count``, the even ones with zero factor), the cylinder
    (``inner`` ignored) and the annulus (``n = 1`` radial modes ``m = 1..count``).

    Returns ``(omega, factor, walls)``: frequencies (rad/s), the factors
    ``c_n`` of the expansion of the body-force potential ``x`` (or ``r``) on the
    shapes (``eta_n'' + omega_n^2 eta_n = -(omega_n^2/g) c_n a(t)`` for a surge
    acceleration ``a``), and ``{wall: shape values at that wall}``."""
    if kind == "rectangle":
        width = outer - inner
        n = np.arange(1, count + 1)
        k = n * math.pi / width
        factor = np.where(n % 2 == 1, -4.0 * width / (n * math.pi) ** 2, 0.0)
        walls = {"left": np.ones(count), "right": np.cos(n * math.pi)}
    elif kind in ("cylinder", "annulus"):
        a, b = (0.0, outer) if kind == "cylinder" else (inner, outer)
        k, funcs, (alpha, beta) = _radial_modes(kind, a, b, count, 1)
        factor = _radial_factors(k, alpha, beta, a, b)
        walls = {"outer": np.array([fn(b) for fn in funcs])}
        if kind == "annulus":
            walls["inner"] = np.array([fn(a) for fn in funcs])
    else:
        raise ValueError(f"kind must be 'rectangle', 'cylinder' or 'annulus', got {kind!r}")
    return np.sqrt(g * k * np.tanh(k * depth)), factor, walls


def axisymmetric_surge_response(
    kind: str,
    radius_inner: float,
    radius_outer: float,
    depth: float,
    r: float,
    *,
    t: np.ndarray | None = None,
    harmonic: tuple[float, float, float] | None = None,
    record: tuple[np.ndarray, np.ndarray] | None = None,
    n_modes: int = 30,
    g: float = 9.81,
) -> np.ndarray:
    """Linear ``cos(theta)`` amplitude of the relative elevation at radius
    ``r`` of a cylinder (``kind="cylinder"``, ``radius_inner`` ignored) or an
    annulus (``kind="annulus"``) under surge acceleration ``a(t)``
    (``harmonic=(A, w, phase)`` at times ``t``, or ``record=(times, a)``), from rest.

    The n = 1 body-force potential ``a(t) r`` is expanded on the radial modes
    ``C_m(r)`` with weight ``r``: ``c_m = int r^2 C_m dr / int r C_m^2 dr``.
    """
    a, b = (0.0, radius_outer) if kind == "cylinder" else (radius_inner, radius_outer)
    k, funcs, (alpha, beta) = _radial_modes(kind, a, b, n_modes, 1)
    factors = _radial_factors(k, alpha, beta, a, b)
    out = None
    for kk, fn, cm in zip(k, funcs, factors, strict=True):
        wn = math.sqrt(g * kk * math.tanh(kk * depth))
        shape = fn(r)
        if harmonic is not None:
            A, om, ph = harmonic
            tt = np.asarray(t, dtype=float)
            # quasi-static part summed in closed form below (sum of c_m C_m(r) = r)
            resp = oscillator_harmonic(wn, -(wn**2 / g) * cm * A, om, ph, tt) + (cm * A / g) * np.cos(om * tt + ph)
        elif record is not None:
            times, acc = record
            resp = sdof_piecewise_linear(wn, times, -(wn**2 / g) * cm * np.asarray(acc))
        else:
            raise ValueError("give harmonic=(A, w, phase) with t, or record=(times, a)")
        out = shape * resp if out is None else out + shape * resp
    if harmonic is not None:
        A, om, ph = harmonic
        out = out - (A / g) * r * np.cos(om * np.asarray(t, dtype=float) + ph)
    return out


# ----------------------------------------------------------------------------- standing waves
def standing_wave_frequency_coefficient(kh: float) -> float:
    """``omega_2`` of ``omega = omega_0 (1 + omega_2 (k a)^2)`` for third-order
    standing waves of depth ``h`` (Tadjbakhsh and Keller 1960):
    ``omega_2 = (9 T^-4 - 12 T^-2 - 3 - 2 T^2) / 64``, ``T = tanh(k h)``.
    It is -1/8 in deep water and changes sign at ``k h = 1.0581``."""
    T = math.tanh(kh)
    return (9.0 / T**4 - 12.0 / T**2 - 3.0 - 2.0 * T**2) / 64.0


def standing_wave_frequency(k: float, depth: float, a: float, g: float = 9.81) -> float:
    """Third-order frequency (rad/s) of the standing wave ``a cos(kx) cos(wt) + ...``."""
    w0 = math.sqrt(g * k * math.tanh(k * depth))
    return w0 * (1.0 + standing_wave_frequency_coefficient(k * depth) * (k * a) ** 2)


def critical_depth() -> float:
    """``k h`` at which the third-order frequency correction vanishes (1.0581)."""
    return so.brentq(standing_wave_frequency_coefficient, 0.5, 2.0, xtol=1e-14)


def second_order_standing_wave(k: float, depth: float, a: float, s: np.ndarray) -> np.ndarray:
    """Elevation of the second-order standing wave at the instant of maximum
    elevation (the liquid is then at rest: the potential is uniform),
    ``eta = a cos(k s) + (k a^2 / 8) (T + 3/T^3) cos(2 k s)``, ``T = tanh(kh)``;
    ``s`` is the distance from the antinode (m). The second order of the periodic
    wave is ``(k a^2/8) [(T + 1/T) + (3/T^3 - 1/T) cos(2 w t)] cos(2 k s)``
    (Tadjbakhsh and Keller 1960; derived again in docs/fluid.md section 8.1, and
    :func:`_stokes_expansion` gives it to round-off). An earlier version had
    ``T - 2/T + 3/T^3`` (the mean term with ``T - 1/T``): that start excites a free
    wave of ``2/T`` in those units, measured on the 2-D model (docs/fluid.md 8.1)."""
    T = math.tanh(k * depth)
    return a * np.cos(k * s) + (k * a * a / 8.0) * (T + 3.0 / T**3) * np.cos(2.0 * k * s)


def cylinder_second_order_modes(
    radius: float, depth: float, a: float, t: np.ndarray, n_modes: int = 40, g: float = 9.81
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Second-order surface modes of the free first ``n = 1`` standing wave of an upright cylinder,
    started from rest with the linear shape (docs/verification.md, "Non-linear 3-D"):
    ``eta = a J_1(k r)/J_1(k R) cos(theta)`` and ``phi = 0`` at ``t = 0``, ``J_1'(k R) = 0``,
    ``omega^2 = g k tanh(k h)``. Returns per harmonic ``n`` in ``(0, 2)`` the radial wave numbers
    ``kappa`` (1/m, ``J_n'(kappa R) = 0``, ``n_modes`` of them) and the amplitudes ``e`` (m,
    ``(len(t), n_modes)``) of the modes ``J_n(kappa r) cos(n theta)`` in the elevation, to second
    order in ``a`` (the uniform ``n = 0`` mode stays zero: the volume is kept).

    Stokes expansion about the still level: with the first-order
    ``eta_1 = a J cos(theta) cos(wt)``, ``phi_1 = -(g a/w) J cos(theta) cosh(k(z+h))/cosh(kh) sin(wt)``,
    the second order obeys at ``z = 0``

        eta_2,t - phi_2,z = eta_1 phi_1,zz - grad_h phi_1 . grad_h eta_1,
        phi_2,t + g eta_2 = -eta_1 phi_1,tz - |grad phi_1|^2 / 2,

    whose right-hand sides are harmonics 0 and 2 in theta and 0 and ``2 w`` in time. A surface mode
    (``w_m^2 = g kappa tanh(kappa h)``) obeys ``e'' + w_m^2 e = (w_m^2/g) D_m + K_m'`` (``K_m``,
    ``D_m`` the radial projections of the right-hand sides, weight ``r``) from ``e = e' = 0``:
    closed form. Not valid near an internal resonance ``w_m = 2 w`` (it raises there)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    R, h = float(radius), float(depth)
    k = float(ss.jnp_zeros(1, 1)[0]) / R
    T = math.tanh(k * h)
    w = math.sqrt(g * k * T)
    # radial quadrature on [0, R] (smooth Bessel products; 4 points per mode resolve the highest)
    xq, wq = np.polynomial.legendre.leggauss(max(200, 4 * n_modes))
    rq, wq = 0.5 * R * (xq + 1.0), 0.5 * R * wq
    J1R = ss.jv(1, k * R)
    J = ss.jv(1, k * rq) / J1R
    Jp = k * ss.jvp(1, k * rq) / J1R
    A, B, C = Jp * Jp, J * J / (rq * rq), J * J
    forcing = {  # per harmonic: kinematic (x g a^2/w sin cos), dynamic (x a^2 cos^2), (x a^2 sin^2)
        0: (0.5 * (A + B - k * k * C), 0.5 * w * w * C, -0.25 * (g / w) ** 2 * (A + B + (k * T) ** 2 * C)),
        2: (0.5 * (A - B - k * k * C), 0.5 * w * w * C, -0.25 * (g / w) ** 2 * (A - B + (k * T) ** 2 * C)),
    }
    out = {}
    for n, (fk, fc, fs) in forcing.items():
        kappas = ss.jnp_zeros(n, n_modes) / R
        e = np.empty((t.size, n_modes))
        for m, kappa in enumerate(kappas):
            Zq = ss.jv(n, kappa * rq)
            wz = wq * rq * Zq / float(np.sum(wq * rq * Zq * Zq))
            wm2 = g * kappa * math.tanh(kappa * h)
            if abs(wm2 - 4.0 * w * w) < 1e-3 * wm2:
                raise ValueError(f"internal resonance: harmonic {n} mode kappa R = {kappa * R:.4f} at twice omega_11")
            km, dc, ds = float(wz @ fk) * g * a * a / w, float(wz @ fc) * a * a, float(wz @ fs) * a * a
            F0 = wm2 / g * 0.5 * (dc + ds)
            F2 = wm2 / g * 0.5 * (dc - ds) + km * w
            wm = math.sqrt(wm2)
            free = np.cos(wm * t)
            e[:, m] = F0 / wm2 * (1.0 - free) + F2 / (wm2 - 4.0 * w * w) * (np.cos(2.0 * w * t) - free)
        out[n] = (kappas, e)
    return out


def cylinder_second_order_standing_wave(
    radius: float, depth: float, a: float, r: np.ndarray, t: np.ndarray, n_modes: int = 400, g: float = 9.81
) -> tuple[np.ndarray, np.ndarray]:
    """The amplitudes ``(c0, c2)`` (m, ``(len(t), len(r))``) of ``1`` and ``cos(2 theta)`` in the
    elevation of :func:`cylinder_second_order_modes`' wave, summed over ``n_modes`` radial modes per
    harmonic. The series converges slowly (the start excites short free waves; measured: 400 modes
    within 6e-5 of the peak of 800), so compare a discretisation with the modes it resolves."""
    r = np.atleast_1d(np.asarray(r, dtype=float))
    modes = cylinder_second_order_modes(radius, depth, a, t, n_modes, g)
    c0, c2 = (modes[n][1] @ ss.jv(n, modes[n][0][:, None] * r[None, :]) for n in (0, 2))
    return c0, c2


def _rectangle_surface(width: float, depth: float, n_modes: int = 6, n_points: int = 64) -> dict:
    """The still surface ``[0, L]`` of a rectangular tank for :func:`_stokes_frequency_shift`: Gauss
    points, the first mode ``cos(pi x/L)`` and the modes ``cos(m pi x/L)``, ``m = 1..n_modes``."""
    x, w = np.polynomial.legendre.leggauss(n_points)
    x, w = 0.5 * width * (x + 1.0), 0.5 * width * w
    k = math.pi / width
    modes = [(m * k, np.cos(m * k * x), (-m * k * np.sin(m * k * x))[None]) for m in range(1, n_modes + 1)]
    return {"W": w, "Phi": np.cos(k * x), "GPhi": (-k * np.sin(k * x))[None], "k": k, "h": float(depth), "modes": modes}


def _periodic_surface(wavelength: float, depth: float, n_modes: int = 6, n_points: int = 32) -> dict:
    """One wavelength of a periodic channel for :func:`_expand`'s rotating (here: progressive) first
    order, ``eta_1 = a cos(kx - tau)``: the modes ``cos(m k x)``, ``sin(m k x)``, ``m = 1..n_modes``,
    on equally spaced points (exact for periodic trigonometric products). Its frequency is Stokes'
    third-order progressive wave (a test of the rotating expansion)."""
    L = float(wavelength)
    x = L * np.arange(n_points) / n_points
    w = np.full(n_points, L / n_points)
    k = 2.0 * math.pi / L
    modes = []
    for m in range(1, n_modes + 1):
        modes.append((m * k, np.cos(m * k * x), (-m * k * np.sin(m * k * x))[None]))
        modes.append((m * k, np.sin(m * k * x), (m * k * np.cos(m * k * x))[None]))
    return {
        "W": w, "Phi": np.cos(k * x), "GPhi": (-k * np.sin(k * x))[None], "k": k, "h": float(depth), "modes": modes,
        "PhiS": np.sin(k * x), "GPhiS": (k * np.cos(k * x))[None],
    }  # fmt: skip


def _cylinder_surface(
    radius: float, depth: float, n_modes: int = 30, n_theta: int = 16, rotating: bool = False
) -> dict:
    """The still surface of an upright cylinder for :func:`_stokes_frequency_shift`: Gauss points in
    ``r`` times ``n_theta`` angles, the first mode ``J_1(k r)/J_1(k R) cos(theta)`` and the modes of
    harmonics 0 and 2 (``J_n(kappa r) cos(n theta)``, ``J_n'(kappa R) = 0``); gradients in the
    orthonormal polar frame ``(d/dr, d/(r dtheta))``."""
    R = float(radius)
    xq, wq = np.polynomial.legendre.leggauss(max(200, 4 * n_modes))
    r, wr = 0.5 * R * (xq + 1.0), 0.5 * R * wq
    th = 2.0 * math.pi * np.arange(n_theta) / n_theta
    rr, tt = (v.ravel() for v in np.meshgrid(r, th, indexing="ij"))
    W = np.repeat(wr * r * 2.0 * math.pi / n_theta, n_theta)
    xi = float(ss.jnp_zeros(1, 1)[0])
    k = xi / R
    J, Jp = ss.jv(1, k * rr) / ss.jv(1, xi), k * ss.jvp(1, k * rr) / ss.jv(1, xi)
    modes = []
    for n, fam in _cylinder_second_order_labels(rotating):
        cs, sn = (np.cos, np.sin) if fam == "c" else (np.sin, lambda x: -np.cos(x))
        for kap in ss.jnp_zeros(n, n_modes) / R:
            Jn, Jnp = ss.jv(n, kap * rr), kap * ss.jvp(n, kap * rr)
            modes.append((kap, Jn * cs(n * tt), np.array([Jnp * cs(n * tt), -n * Jn * sn(n * tt) / rr])))
    grad = np.array([Jp * np.cos(tt), -J * np.sin(tt) / rr])
    out = {"W": W, "Phi": J * np.cos(tt), "GPhi": grad, "k": k, "h": float(depth), "modes": modes}
    if rotating:
        out["PhiS"], out["GPhiS"] = J * np.sin(tt), np.array([Jp * np.sin(tt), J * np.cos(tt) / rr])
    return out


def _cylinder_second_order_labels(rotating: bool) -> list[tuple[int, str]]:
    """The second-order harmonics of the cylinder's first-mode wave: ``(n, family)``; a rotating
    wave adds ``sin(2 theta)``."""
    return [(0, "c"), (2, "c")] + ([(2, "s")] if rotating else [])


def _stokes_frequency_shift(surface: dict, a: float, g: float = 9.81, n_tau: int = 16) -> float:
    """``delta`` of :func:`_stokes_expansion`."""
    return _stokes_expansion(surface, a, g, n_tau)[0]


def _stokes_expansion(surface: dict, a: float, g: float = 9.81, n_tau: int = 16) -> tuple[float, np.ndarray]:
    """``(delta, e0)``: the relative frequency change ``delta`` (``omega = omega_0 (1 + delta)``) of
    the free standing wave ``eta = a Phi cos(tau) + ...`` of the first mode ``Phi`` of a vertical-
    walled tank, to third order in ``a`` (Lindstedt-Poincare, docs/fluid.md section 11.3): the
    second-order periodic solution in the surface modes of ``surface`` (each mode ``Z`` with the
    potential's depth factor ``cosh(kappa (z + h))/cosh(kappa h)``), then the condition that the
    third-order forcing has no part resonant with ``Phi``: ``delta = -(S_k + (omega/g) C_d)/(2 omega
    a)``, ``S_k`` the ``sin(tau)`` part of the kinematic forcing's ``Phi`` projection, ``C_d`` the
    ``cos(tau)`` part of the dynamic one's. The surface conditions are expanded about ``z = 0`` as
    in :func:`cylinder_second_order_modes`; products are evaluated on the points of ``surface`` and
    ``n_tau`` phases (exact for the trigonometric degree 4 in ``tau``). On a rectangle it gives
    Tadjbakhsh and Keller's coefficient (:func:`standing_wave_frequency_coefficient`) to round-off
    (tested). ``e0``: the amplitudes of the modes of ``surface`` in the second-order elevation at
    ``tau = 0``, the instant the liquid is at rest (``phi = 0`` to second order)."""
    return _expand(surface, a, g, n_tau)[:2]


def _expand(
    surface: dict, a: float, g: float = 9.81, n_tau: int = 16, beta: float = 1.0
) -> tuple[float, np.ndarray, np.ndarray]:
    """:func:`_stokes_expansion` and ``f0``, the second-order potential's mode amplitudes at ``tau = 0``.
    With ``surface["PhiS"]`` (the first mode's partner, ``J_1 sin(theta)`` for the cylinder) the
    first order is the rotating wave ``eta_1 = a (Phi cos(tau) + PhiS sin(tau))`` instead of the
    standing one (the swirling wave of :func:`cylinder_swirling_wave_frequency_coefficient`); with
    ``beta`` the elliptic wave ``a (Phi cos(tau) + beta PhiS sin(tau))``, of which only the second order
    (``e0``, ``f0``) is meant (the returned ``delta`` is the ``Phi`` projection's alone)."""
    W, Phi, GPhi, k, h = surface["W"], surface["Phi"], surface["GPhi"], surface["k"], surface["h"]
    T = math.tanh(k * h)
    w = math.sqrt(g * k * T)
    tau = 2.0 * math.pi * np.arange(n_tau) / n_tau
    s, c = np.sin(tau)[:, None], np.cos(tau)[:, None]
    s2, c2 = np.sin(2.0 * tau), np.cos(2.0 * tau)

    def dot(A, B):  # gradients (n_components, n_tau, n_points)
        return np.sum(A * B, axis=0)

    # first order at z = 0: eta_1 = a Y, phi_1 = P X cosh(k(z + h))/cosh(kh), phi_1,t = w P Y (...),
    # standing: Y = Phi cos(tau), X = Phi sin(tau); rotating: Y = Phi cos + PhiS sin, X = Phi sin - PhiS cos
    P = -g * a / w
    Y, GY = Phi * c, GPhi[:, None, :] * c[None]
    X, GX = Phi * s, GPhi[:, None, :] * s[None]
    if "PhiS" in surface:
        PhiS, GPhiS = beta * surface["PhiS"], beta * surface["GPhiS"]
        Y, GY = Y + PhiS * s, GY + GPhiS[:, None, :] * s[None]
        X, GX = X - PhiS * c, GX - GPhiS[:, None, :] * c[None]
    eta1, geta1 = a * Y, a * GY
    p1z, p1zz, p1zzz = P * k * T * X, P * k * k * X, P * k**3 * T * X
    gp1, gp1z = P * GX, P * k * T * GX
    p1tz, p1tzz = w * P * k * T * Y, w * P * k * k * Y
    # second order: forcing, then per mode the periodic (e, f) of harmonics 0 and 2 in tau
    K2 = eta1 * p1zz - dot(gp1, geta1)
    D2 = -eta1 * p1tz - 0.5 * (dot(gp1, gp1) + p1z * p1z)
    eta2, p2z, p2zz, p2tz = (np.zeros_like(eta1) for _ in range(4))
    geta2, gp2 = np.zeros_like(geta1), np.zeros_like(geta1)
    e0 = np.empty(len(surface["modes"]))
    f0 = np.empty(len(surface["modes"]))
    for i, (kap, Z, GZ) in enumerate(surface["modes"]):
        wz = W * Z / float(Z @ (W * Z))
        Km, Dm = K2 @ wz, D2 @ wz
        Tm = math.tanh(kap * h)
        wm2 = g * kap * Tm
        # w e' = (w_m^2/g) f + K,  w f' + g e = D  (' = d/dtau); the means, then harmonic 2 (Ec, Es, Fc, Fs)
        M = np.array([[0, 2 * w, -wm2 / g, 0], [-2 * w, 0, 0, -wm2 / g], [g, 0, 0, 2 * w], [0, g, -2 * w, 0]])
        rhs = [2.0 / n_tau * Km @ c2, 2.0 / n_tau * Km @ s2, 2.0 / n_tau * Dm @ c2, 2.0 / n_tau * Dm @ s2]
        Ec, Es, Fc, Fs = np.linalg.solve(M, rhs)
        e = Dm.mean() / g + Ec * c2 + Es * s2
        f = -g * Km.mean() / wm2 + Fc * c2 + Fs * s2
        e0[i], f0[i] = e[0], f[0]
        fp = 2.0 * (Fs * c2 - Fc * s2)
        eta2 += e[:, None] * Z
        geta2 += e[None, :, None] * GZ[:, None, :]
        p2z += (f * kap * Tm)[:, None] * Z
        p2zz += (f * kap * kap)[:, None] * Z
        gp2 += f[None, :, None] * GZ[:, None, :]
        p2tz += (w * fp * kap * Tm)[:, None] * Z
    # third order: the kinematic and dynamic forcing, projected on Phi
    N3k = (
        eta1 * p2zz + eta2 * p1zz + 0.5 * eta1 * eta1 * p1zzz
        - dot(gp1, geta2) - dot(gp2, geta1) - eta1 * dot(gp1z, geta1)
    )  # fmt: skip
    N3d = -(
        eta1 * p2tz + eta2 * p1tz + 0.5 * eta1 * eta1 * p1tzz
        + dot(gp1, gp2) + p1z * p2z + eta1 * (dot(gp1, gp1z) + p1z * p1zz)
    )  # fmt: skip
    wphi = W * Phi / float(Phi @ (W * Phi))
    S_k = 2.0 / n_tau * (N3k @ wphi) @ np.sin(tau)
    C_d = 2.0 / n_tau * (N3d @ wphi) @ np.cos(tau)
    return float(-(S_k + w / g * C_d) / (2.0 * w * a)), e0, f0


def cylinder_standing_wave_frequency_coefficient(depth_over_radius: float, n_modes: int = 30) -> float:
    """``omega_2`` of ``omega = omega_11 (1 + omega_2 (a/R)^2)`` for the free planar standing wave of the
    first mode of an upright cylinder, ``eta = a J_1(k r)/J_1(k R) cos(theta) cos(omega t) + ...``
    (``a`` the first-order amplitude at the wall), to third order (:func:`_stokes_frequency_shift`).
    Values: -0.3178 at h/R = 1.5, -0.3230 at 3 (deep), +0.497 at 0.4; zero at h/R = 0.5031
    (:func:`cylinder_critical_depth`); singular near h/R = 1.0, where the second radial mode of harmonic
    0 has twice omega_11 (an internal resonance the expansion excludes). Converged in ``n_modes``
    (30: within 1e-6 of 80)."""
    a = 1e-3
    return _stokes_frequency_shift(_cylinder_surface(1.0, depth_over_radius, n_modes), a) / a**2


def cylinder_standing_wave_start(radius: float, depth: float, a: float, n_modes: int = 30, g: float = 9.81):
    """The elevation ``eta(r, theta)`` (m; a function of arrays) of the periodic planar standing wave
    of the first mode to second order at the instant the liquid is at rest (``phi = 0``): ``a
    J_1(k r)/J_1(k R) cos(theta)`` plus the harmonics 0 and 2 of :func:`_stokes_expansion`. A start
    that excites no free second-order waves (the cylinder's analogue of :func:`second_order_standing_wave`)."""
    R = float(radius)
    _delta, e0 = _stokes_expansion(_cylinder_surface(R, depth, n_modes), a, g)
    xi = float(ss.jnp_zeros(1, 1)[0])

    def eta(r, theta):
        r, theta = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
        return a * ss.jv(1, xi * r / R) / ss.jv(1, xi) * np.cos(theta) + _cylinder_mode_sum(
            R, n_modes, False, e0, r, theta
        )

    return eta


def _cylinder_mode_sum(radius, n_modes, rotating, amps, r, theta):
    """``sum amps_m J_n(kappa_m r) cos|sin(n theta)`` over the second-order modes of
    :func:`_cylinder_surface` (the same order: :func:`_cylinder_second_order_labels`, ``n_modes`` each)."""
    out = 0.0
    i = 0
    for n, fam in _cylinder_second_order_labels(rotating):
        trig = np.cos(n * theta) if fam == "c" else np.sin(n * theta)
        for kap in ss.jnp_zeros(n, n_modes) / float(radius):
            out = out + amps[i] * ss.jv(n, kap * r) * trig
            i += 1
    return out


def cylinder_swirling_wave_frequency_coefficient(depth_over_radius: float, n_modes: int = 30) -> float:
    """``omega_2`` of ``omega = omega_11 (1 + omega_2 (a/R)^2)`` for the free swirling (rotating) wave of
    the first mode of an upright cylinder, ``eta = a J_1(k r)/J_1(k R) cos(theta - omega t) + ...``, to
    third order (:func:`_expand` with the rotating first order; the same expansion gives Stokes'
    progressive wave exactly, tested). Values: +0.261 at h/R = 1.5 and 3, +0.942 at 0.4: the swirling
    wave stiffens where the planar one softens (compare
    :func:`cylinder_standing_wave_frequency_coefficient`)."""
    a = 1e-3
    return _stokes_frequency_shift(_cylinder_surface(1.0, depth_over_radius, n_modes, rotating=True), a) / a**2


def cylinder_swirling_wave_start(radius: float, depth: float, a: float, n_modes: int = 30, g: float = 9.81):
    """``(eta, psi)``: functions of ``(r, theta)`` arrays giving the elevation (m) and the surface
    potential (m^2/s) of the swirling wave of :func:`cylinder_swirling_wave_frequency_coefficient` at
    ``t = 0`` to second order (crest at ``theta = 0``, turning towards positive ``theta``): ``eta = a J
    cos(theta) + eta_2``, ``psi = phi_1 + eta_1 phi_1,z + phi_2`` at ``z = 0``, ``phi_1 = (g a/w) J
    sin(theta)`` there. A start that launches no free second-order waves."""
    return cylinder_forced_wave_start(radius, depth, a, 0.0, n_modes, g)  # the elliptic wave with B = 0


def cylinder_forced_wave_start(radius: float, depth: float, A: float, B: float, n_modes: int = 30, g: float = 9.81):
    """``(eta, psi)`` (m, m^2/s; functions of ``(r, theta)`` arrays) at ``t = 0`` of the first-mode wave
    ``eta_1 = A J cos(theta - Omega t) + B J cos(theta + Omega t)`` (``J = J_1(k r)/J_1(k R)``; ``A``, ``B``
    the wall amplitudes (m) of the counter-rotating parts: a steady state of
    :func:`cylinder_swirl_steady_states` times ``R``) to second order: at ``t = 0`` ``eta = (A + B) J
    cos(theta) + eta_2`` and ``phi_1 = (g/omega)(A - B) J sin(theta)``, the second order that of the free
    elliptic wave (:func:`_expand`; the forcing and ``Omega - omega_11`` enter at third order). ``A = B``
    is :func:`cylinder_standing_wave_start` (to round-off, tested) and ``B = 0`` defines
    :func:`cylinder_swirling_wave_start`."""
    R = float(radius)
    a = float(A) + float(B)
    xi = float(ss.jnp_zeros(1, 1)[0])
    k = xi / R
    T = math.tanh(k * depth)
    w = math.sqrt(g * k * T)
    if a == 0.0:  # a pure counter-rotation of equal parts is impossible (A = -B: the standing wave in sin)
        raise ValueError("cylinder_forced_wave_start: A + B must not be zero")
    beta = (float(A) - float(B)) / a
    _delta, e0, f0 = _expand(_cylinder_surface(R, depth, n_modes, rotating=True), a, g, beta=beta)

    def eta(r, theta):
        r, theta = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
        return a * ss.jv(1, k * r) / ss.jv(1, xi) * np.cos(theta) + _cylinder_mode_sum(R, n_modes, True, e0, r, theta)

    def psi(r, theta):
        r, theta = np.asarray(r, dtype=float), np.asarray(theta, dtype=float)
        J = ss.jv(1, k * r) / ss.jv(1, xi)
        phi1 = (g * a * beta / w) * J * np.sin(theta)
        return phi1 + a * J * np.cos(theta) * k * T * phi1 + _cylinder_mode_sum(R, n_modes, True, f0, r, theta)

    return eta, psi


def _cylinder_surge_participation(radius: float) -> float:
    """``Gamma`` (m): the projection of ``x = r cos(theta)`` on the first mode ``J_1(k r)/J_1(k R)
    cos(theta)`` (weight ``r``), so that a surge acceleration ``a_x`` forces the mode's wall amplitude
    as ``zeta'' + omega^2 zeta = -(omega^2/g) Gamma a_x`` (the modal forcing of this module)."""
    R = float(radius)
    xi = float(ss.jnp_zeros(1, 1)[0])
    x, w = np.polynomial.legendre.leggauss(200)
    r, w = 0.5 * R * (x + 1.0), 0.5 * R * w
    J = ss.jv(1, xi * r / R) / ss.jv(1, xi)
    return float(np.sum(w * r * r * J) / np.sum(w * r * J * J))


#: (planar stable, swirl stable) -> the regime's name in :func:`cylinder_swirl_regimes`
_REGIMES = {
    (True, False): "planar only",
    (False, False): "irregular",
    (False, True): "swirl",
    (True, True): "planar or swirl",
}


@functools.lru_cache(maxsize=64)
def _swirl_normal_form(depth_over_radius: float, amplitude_over_radius: float):
    """``(c1, c2, F, flow, growth)`` of the normal form of :func:`cylinder_swirl_regimes`: ``flow(y, nu)``
    the right-hand side for ``y = (Re A, Im A, Re B, Im B)``, ``growth(A, B, nu)`` the largest real part
    of the eigenvalues of its Jacobian at a steady state (per unit ``omega_11 t``)."""
    h = float(depth_over_radius)
    k = float(ss.jnp_zeros(1, 1)[0])
    c1 = cylinder_swirling_wave_frequency_coefficient(h)
    c2 = 4.0 * cylinder_standing_wave_frequency_coefficient(h) - c1
    F = k * math.tanh(k * h) * _cylinder_surge_participation(1.0) * float(amplitude_over_radius) / 4.0

    def flow(y, nu):
        A, B = y[0] + 1j * y[1], y[2] + 1j * y[3]
        dA = -1j * ((c1 * abs(A) ** 2 + c2 * abs(B) ** 2 - nu) * A - F)
        dB = -1j * ((c1 * abs(B) ** 2 + c2 * abs(A) ** 2 - nu) * B - F)
        return np.array([dA.real, dA.imag, dB.real, dB.imag])

    def growth(A, B, nu):
        y, jac, d = np.array([A, 0.0, B, 0.0]), np.empty((4, 4)), 1e-7
        for j in range(4):
            e = np.zeros(4)
            e[j] = d
            jac[:, j] = (flow(y + e, nu) - flow(y - e, nu)) / (2.0 * d)
        return float(np.max(np.linalg.eigvals(jac).real))

    return c1, c2, F, flow, growth


def _unstable(growth: float) -> float:
    """A steady state's growth rate, 0 where it is stable (eigenvalues within 1e-9 of the imaginary
    axis: the flow is Hamiltonian, so a stable state's eigenvalues are imaginary up to round-off)."""
    return float(growth) if growth >= 1e-9 else 0.0


def cylinder_planar_steady_states(depth_over_radius: float, amplitude_over_radius: float, ratio: float):
    """The planar steady waves of :func:`cylinder_swirl_regimes`' normal form at ``Omega/omega_11 =
    ratio``: a list of ``(a/R, growth)``, ``a`` the signed wall amplitude of ``eta = a J_1(k r)/J_1(k R)
    cos(theta) cos(Omega t)`` under ``x = X0 cos(Omega t)``, ``growth`` the growth rate (1/rad of
    ``omega_11 t``) of its most unstable perturbation (<= 0: stable), smallest ``|a|`` first."""
    c1, c2, F, _flow, growth = _swirl_normal_form(depth_over_radius, amplitude_over_radius)
    nu = float(ratio) - 1.0
    xs = sorted((x.real for x in np.roots([c1 + c2, 0.0, -nu, -F]) if abs(x.imag) < 1e-12), key=abs)
    return [(2.0 * x, _unstable(growth(x, x, nu))) for x in xs]


def cylinder_swirl_regimes(depth_over_radius: float, amplitude_over_radius: float, ratios) -> list[str]:
    """The steady-state regime of the first-mode pair of an upright cylinder under longitudinal
    harmonic surge ``x = X0 cos(Omega t)``, per forcing-frequency ratio ``Omega/omega_11`` in
    ``ratios``: ``"planar only"``, ``"irregular"`` (no stable steady wave), ``"swirl"`` or ``"planar or
    swirl"`` (both stable). From the cubic normal form of the mode pair (Miles 1984), written for the
    counter-rotating amplitudes ``A``, ``B`` (in units of R; time in ``1/omega_11``):

        i A' = (c1 |A|^2 + c2 |B|^2 - nu) A - F,   i B' = (c1 |B|^2 + c2 |A|^2 - nu) B - F,

    ``nu = Omega/omega_11 - 1``, ``c1`` the swirling wave's coefficient
    (:func:`cylinder_swirling_wave_frequency_coefficient`), ``c1 + c2 = 4`` times the planar one
    (:func:`cylinder_standing_wave_frequency_coefficient`: a planar wave is ``A = B``), ``F = k tanh(kh)
    Gamma X0 / 4`` (:func:`_cylinder_surge_participation`). Steady states (planar ``A = B``; swirl ``A !=
    B``, both real) and their stability (the eigenvalues of the linearised flow). Inviscid; valid for
    small ``X0/R`` and away from the internal resonance near h/R = 1.0."""
    h, x0 = depth_over_radius, amplitude_over_radius
    out = []
    for ratio in np.atleast_1d(np.asarray(ratios, dtype=float)):
        p = any(g == 0.0 for _a, g in cylinder_planar_steady_states(h, x0, ratio))
        sw = any(g == 0.0 for _A, _B, g in cylinder_swirl_steady_states(h, x0, ratio))
        out.append(_REGIMES[p, sw])
    return out


def cylinder_swirl_steady_states(depth_over_radius: float, amplitude_over_radius: float, ratio: float):
    """The swirling steady waves of :func:`cylinder_swirl_regimes`' normal form at ``Omega/omega_11 =
    ratio``: a list of ``(A/R, B/R, growth)``, ``A > B`` the wall amplitudes of the counter-rotating
    parts of ``eta = J_1(k r)/J_1(k R) (A cos(theta - Omega t) + B cos(theta + Omega t))`` under ``x = X0
    cos(Omega t)`` (the crest turning towards positive ``theta``; the mirror image, ``A`` and ``B``
    swapped, is the same state turning the other way), ``growth`` as in
    :func:`cylinder_planar_steady_states`; empty where the normal form has no swirl."""
    c1, c2, F, _flow, growth = _swirl_normal_form(depth_over_radius, amplitude_over_radius)
    nu = float(ratio) - 1.0
    # A != B: with S = A + B, D = A B: c1 S^2 - (c1 + c2) D = nu and S (c1 S^2 - nu - (3 c1 - c2) D) = 2 F
    q = (3.0 * c1 - c2) / (c1 + c2)
    out = []
    for S in np.roots([c1 - q * c1, 0.0, q * nu - nu, -2.0 * F]):
        if abs(S.imag) < 1e-12:
            S = S.real
            D = (c1 * S * S - nu) / (c1 + c2)
            if S * S - 4.0 * D > 1e-14:
                root = math.sqrt(S * S - 4.0 * D)
                A, B = (S + root) / 2.0, (S - root) / 2.0
                out.append((A, B, _unstable(growth(A, B, nu))))
    return out


def cylinder_critical_depth() -> float:
    """``h/R`` at which the first planar mode of an upright cylinder turns from a hardening (shallow)
    to a softening (deep) frequency: the root of :func:`cylinder_standing_wave_frequency_coefficient`."""
    return so.brentq(cylinder_standing_wave_frequency_coefficient, 0.45, 0.6, xtol=1e-8)


# ----------------------------------------------------------------------------- parametric resonance
def mathieu_growth_rate(omega_n: float, epsilon: float, forcing_omega: float) -> float:
    """Floquet growth rate (1/s) of ``x'' + omega_n^2 (1 + epsilon cos(W t)) x = 0``
    (``W = forcing_omega``): the linear sloshing mode in a tank heaving with
    acceleration ``epsilon g cos(W t)``. From the monodromy matrix over one
    forcing period (tight-tolerance integration); about ``epsilon omega_n / 4``
    at ``W = 2 omega_n`` for small ``epsilon``."""
    period = 2.0 * math.pi / forcing_omega

    def rhs(t, y):
        return [y[1], -(omega_n**2) * (1.0 + epsilon * math.cos(forcing_omega * t)) * y[0]]

    cols = []
    for y0 in ([1.0, 0.0], [0.0, 1.0]):
        sol = si.solve_ivp(rhs, (0.0, period), y0, rtol=1e-12, atol=1e-14, method="DOP853")
        cols.append(sol.y[:, -1])
    mono = np.array(cols).T
    lam = np.linalg.eigvals(mono)
    return float(np.log(np.max(np.abs(lam))) / period)
