"""``[fluid] model = "linear-3d"``: the scenario surface of the 3-D fluid (docs/fluid.md section 11,
docs/scenarios.md).

:mod:`components.fluid.models` (the entry point of the fluid models) calls
:func:`register_models_3d` with its shared tables, so this module does not import it.
"""

from __future__ import annotations

from components.excitation.motion import RigidBodyMotion
from cosim.registry import BuildContext, ModelSpec, register
from cosim.schema import Param, Table

from .harmonics import MAX_HARMONICS
from .steady_start import STATES, steady_wave, steady_wave_problems

__all__ = ["MODELS_3D", "DEFAULT_HARMONICS", "register_models_3d"]

#: the 3-D fluid models
MODELS_3D = ("linear-3d", "nonlinear-3d")

#: the default highest circumferential harmonic
DEFAULT_HARMONICS = 4

#: what :mod:`components.fluid.models` hands over: its mesh table, tank keys, geometry check and table
_SHARED: dict = {}


def _mesh_3d() -> Table:
    base = _SHARED["mesh"]
    return Table(
        params=(
            *base.params,
            Param(
                "harmonics",
                "int",
                "circumferential resolution: the highest harmonic N carried (harmonics n = 0..N, cos and sin; "
                "2N + 1 collocation angles)",
                default=DEFAULT_HARMONICS,
                ge=1,
                le=MAX_HARMONICS,
            ),
        ),
        checks=base.checks,
    )


_INITIAL_WAVE = Table(
    params=(
        Param(
            "state",
            "str",
            "the normal form's steady wave at the scenario's forcing (components.fluid.exact."
            "cylinder_swirl_regimes): planar (the smallest planar wave) or swirl (the least unstable swirling "
            "wave, crest turning towards +theta)",
            choices=STATES,
        ),
        Param(
            "seed",
            "float",
            "a J_1(k r)/J_1(k R) sin(theta) seed added to the elevation, as a fraction of the wave's wall amplitude",
            default=0.0,
            ge=0.0,
            le=1.0,
        ),
    )
)


def _table_3d(model: str) -> Table:
    params = (
        Param(
            "geometry",
            "str",
            "tank shape: upright cylinder or annulus (a 3-D fluid has no rectangular tank)",
            choices=("cylinder", "annulus"),
        ),
        *_SHARED["tank_params"],
        Param(
            "mesh",
            "table",
            "meridian mesh (components.fluid.MeshSpec) and circumferential resolution `harmonics`",
            table=_mesh_3d(),
            default={},
        ),
        Param(
            "surface_mass",
            "str",
            "1-D mass of the free surface along r",
            default="blended",
            choices=("blended", "consistent", "lumped"),
        ),
        Param(
            "wall_points_above",
            "int",
            "interface points above the still level",
            default=None,
            ge=1,
            le=100000,
            default_doc="about two top-element heights apart, at least 2",
        ),
    )
    params = (
        *params,
        Param(
            "initial_surface",
            "str",
            "initial free surface: flat in the tank frame (the paper's start; not at rest when the tank starts "
            "tilted or accelerating) or level (at rest under the initial body force), docs/fluid.md section 2.1",
            default="flat",
            choices=("flat", "level"),
        ),
    )
    if model == "nonlinear-3d":
        params = (
            *params,
            Param(
                "surface_filter",
                "float",
                "fraction of every surface element's top Legendre mode in r removed from the free surface after "
                "each step (docs/fluid.md section 11.3; 0 = off)",
                default=0.0,
                ge=0.0,
                le=1.0,
            ),
            Param(
                "initial_wave",
                "table",
                "start on a steady wave of the cylinder's first mode under the harmonic surge x = X0 cos(omega t) "
                "(a swirl study's start; docs/fluid.md section 11.7), instead of at rest",
                default=None,
                table=_INITIAL_WAVE,
            ),
            Param(
                "end_filter",
                "bool",
                "the element-end filter in r after each step: every harmonic's surface values at every interior "
                "element end replaced by the fit through the other nodes of its two elements (docs/fluid.md "
                "section 11.3)",
                default=False,
            ),
        )
    return Table(params=params, checks=(_SHARED["check_fluid"],))


def _structure_harmonics(scenario: dict) -> int | None:
    """The highest harmonic ``structure.harmonics`` asks for (an int or a list), else None."""
    st = scenario.get("structure") or {}
    h = st.get("harmonics") if isinstance(st, dict) else None
    if h is None:
        return None
    vals = h if isinstance(h, (list, tuple)) else [h]
    try:
        return max(int(v) for v in vals)
    except (TypeError, ValueError):
        return None


def _meridian_motion(motion: RigidBodyMotion | None) -> RigidBodyMotion | None:
    """The ``n = 1`` motion whose modal content derives the meridian mesh (docs/fluid.md 3.2):
    surge and pitch, or sway and roll when only those move (the same problem rotated)."""
    if motion is None:
        return None
    if motion.has_surge or motion.has_pitch or not (motion.has_sway or motion.has_roll):
        return RigidBodyMotion(surge=motion.surge, pitch=motion.pitch, pivot=motion.pivot)
    return RigidBodyMotion(surge=motion.sway, pitch=motion.roll, pivot=motion.pivot)


def _pre_build(p: dict, ctx: BuildContext) -> list[tuple[str, str]]:
    """Problems (key, reason) found before building: the circumferential resolution must carry
    the harmonics ``structure.harmonics`` asks for (docs/coupling.md, harmonic fields)."""
    N = int(p["mesh"]["harmonics"])
    out = []
    wanted = _structure_harmonics(ctx.scenario)
    if wanted is not None and wanted > N:
        out.append(
            (
                "fluid.mesh.harmonics",
                f"the fluid carries harmonics up to {N} but structure.harmonics asks for {wanted}: raise "
                f"fluid.mesh.harmonics to at least {wanted}",
            )
        )
    motion = ctx.shared.get("motion")
    if p["model"] == "nonlinear-3d" and motion is not None and motion.has_pitch and motion.has_roll:
        out.append(
            (
                "excitation.roll",
                "the non-linear 3-D model takes pitch or roll, not both at once (finite rotations do not commute; "
                'the scenario gives no order): drop one, or use fluid.model = "linear-3d" for both',
            )
        )
    if p.get("initial_wave") is not None:
        geometry = _SHARED["geometries"][p["geometry"]].from_table(p)
        out.extend(steady_wave_problems(geometry, motion, p["initial_wave"], p["gravity"]))
    return out


def _build_3d(name: str, p: dict, ctx: BuildContext, model: str):
    from ..resolution import mesh_for_run
    from .component3d import NonlinearFluid3D
    from .linear import LinearFluid3D

    m = p["mesh"]
    N = int(m["harmonics"])
    geometry = _SHARED["geometries"][p["geometry"]].from_table(p)
    motion = ctx.shared.get("motion")
    given = {k: m.get(k) for k in ("nx", "nz", "x_grading", "z_grading", "order")}
    mesh, derived = mesh_for_run(
        geometry, _meridian_motion(motion), ctx.scenario.get("run", {}), given, gravity=p["gravity"]
    )
    cls = LinearFluid3D if model == "linear-3d" else NonlinearFluid3D
    wave = steady_wave(geometry, motion, p["initial_wave"], p["gravity"]) if p.get("initial_wave") else None
    extra = {"initial_surface": p["initial_surface"]} | (
        {} if model == "linear-3d" else {"surface_filter": p["surface_filter"], "end_filter": p["end_filter"]}
    )
    fluid = cls(
        name,
        geometry,
        motion=motion,
        density=p["density"],
        gravity=p["gravity"],
        mesh=mesh,
        harmonics=N,
        surface_mass=p["surface_mass"],
        wall_points_above=p["wall_points_above"],
        **extra,
        **({} if wave is None else {"initial_elevation": wave.eta, "initial_potential": wave.psi}),
    )
    fluid.derived_resolution = derived
    #: the steady wave the run starts on (``[fluid.initial_wave]``), else None
    fluid.initial_wave = wave
    return fluid


_FIELDS_3D = (
    "per wall `<w>` (`outer`; `inner`, `outer` annulus) and harmonic `<f><n>` (`c0`, `c1`, `s1`, ..., `cN`, `sN`): "
    "output `wall_pressure_<w>_<f><n>` (Pa), inputs `wall_normal_acceleration_<w>_<f><n>` (m/s^2) and "
    "`wall_normal_velocity_<w>_<f><n>` (m/s) on the interface heights z (m), the Fourier amplitudes of the "
    "harmonic-field convention (docs/coupling.md); scalar outputs `eta_wall_<w>` (theta = 0, m), `base_shear_x`, "
    "`base_shear_y` (N), `overturning_moment_x`, `overturning_moment_y` (N m; `base_shear`, `overturning_moment` "
    "are the x ones); scalar inputs `tank_acceleration_x`, `tank_acceleration_y` (m/s^2) (docs/fluid.md section 11)."
)

_SUMMARIES = {
    "linear-3d": "linear potential flow in an upright cylinder or annulus, every circumferential harmonic "
    "n = 0..N of both families (surge, sway, heave, pitch, roll)",
    "nonlinear-3d": "non-linear (mixed Eulerian-Lagrangian) potential flow in an upright cylinder or annulus, the "
    "harmonics n = 0..N coupled by the moving free surface (surge, sway, heave, pitch or roll)",
}


def _spec(model: str) -> ModelSpec:
    return ModelSpec(
        name=model,
        role="fluid",
        summary=f"{_SUMMARIES[model]} (components.fluid.three_d, docs/fluid.md section 11).",
        table=_table_3d(model),
        build=lambda name, p, ctx: _build_3d(name, p, ctx, model),
        fields=_FIELDS_3D,
        monitors="`eta_wall_<w>` and `eta_wall_<w>_90`, `_180`, `_270` (m), `base_shear_x`, `base_shear_y` (N), "
        "`overturning_moment_x`, `overturning_moment_y` (N m), `volume_error`, `energy` (J), `min_element_angle` "
        "(deg); see docs/fluid.md section 11.",
    )


def register_models_3d(
    *, mesh: Table, tank_params: tuple, check_fluid, geometries: dict, transverse: set, pre_build: dict
) -> None:
    """Register the 3-D fluid models (called once by :mod:`components.fluid.models`): ``mesh`` its
    ``[fluid.mesh]`` table, ``tank_params`` its radius ... gravity keys, ``check_fluid`` its geometry
    check, ``geometries`` its geometry table; the models are added to ``transverse`` (models that take
    sway and roll) and their pre-build check to ``pre_build``."""
    _SHARED.update(mesh=mesh, tank_params=tank_params, check_fluid=check_fluid, geometries=geometries)
    for m in MODELS_3D:
        register(_spec(m))
        transverse.add(m)
        pre_build[m] = _pre_build
