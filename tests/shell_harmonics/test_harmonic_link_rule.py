"""The scenario's link rule for harmonic fields (docs/coupling.md section 7): structure
``<base>_<f><n>`` <-> fluid ``<base>_<wall>_<f><n>``, checked with a stand-in fluid (a linear
added mass per harmonic, harmonic_toys.py) coupled through the master:

* the links are exactly the expected pairs, for every harmonic and family;
* the coupled free vibration of each harmonic's wet mode equals the exact solution of the
  wet system (its own frequency, the trapezoidal rule's phase), harmonic by harmonic;
* a harmonic beyond the fluid's resolution, a missing family, a one-harmonic fluid and
  contradictory keys stop with exit 2 naming the key;
* the harmonic fields round-trip through a checkpoint bit for bit.
"""

import numpy as np
import pytest
import scipy.linalg as sla
from harmonic_toys import register_toy, unregister_toy

from components.shell.harmonics import HarmonicShell
from cosim.app.cli import main
from cosim.app.recorder import Results
from cosim.app.runner import restart, run
from cosim.app.scenario import build, load_scenario
from cosim.interface import decode_state, encode_state

M_ADDED = [0.8, 0.5, 0.3]  # kg/m^2 for n = 0, 1, 2 (the wall's own mass: 1.9 kg/m^2)
DT = 2e-5  # s; omega dt = 0.08 for the wet n = 1 mode (~690 Hz)

SCENARIO = """
[run]
t_end = 0.004
dt = {dt}
[fluid]
model = "toy-harmonic-fluid"
radius = 0.508
height = 0.5207
points = 21
added_mass = {added}
families = {families}
[structure]
model = "shell"
material = {{ E11 = 52.0e9, E22 = 13.8e9, G12 = 8.6e9, nu12 = 0.25, density = 1900.0 }}
laminate = [{{ angle = 45.0, thickness = 0.0005 }}, {{ angle = -45.0, thickness = 0.0005 }}]
elements = 20
{harmonics}
[coupling]
mode = "implicit"
order = "serial"
accelerator = {{ type = "iqn-model" }}
convergence = {{ type = "auto", tolerance = 1e-12, pressure_floor = 1e-14, displacement_floor = 1e-22 }}
max_iterations = 60
{extra}
"""


@pytest.fixture(autouse=True)
def toy_fluid():
    register_toy()
    yield
    unregister_toy()


def write(tmp_path, harmonics="harmonics = 2", added=M_ADDED, families=("c", "s"), name="toy.toml", extra=""):
    path = tmp_path / name
    fams = "[" + ", ".join(f'"{f}"' for f in families) + "]"
    path.write_text(SCENARIO.format(dt=DT, added=list(added), families=fams, harmonics=harmonics, extra=extra))
    return path


@pytest.mark.parametrize("naming", ["plain", "harmonic"])
def test_links_pair_every_harmonic_and_family(tmp_path, naming):
    # either the fluid names only its one-harmonic fields (the convention gives the rest) or,
    # as the 3-D fluid, it names its harmonic fields itself (un-suffixed -> c1)
    asm = build(load_scenario(write(tmp_path), [f'fluid.naming="{naming}"']))
    pairs = {(lk.source, lk.target) for lk in asm.links}
    expect = set()
    for b in ("c0", "c1", "s1", "c2", "s2"):
        expect.add((f"fluid.wall_pressure_outer_{b}", f"structure.wall_pressure_{b}"))
        expect.add((f"structure.wall_normal_acceleration_{b}", f"fluid.wall_normal_acceleration_outer_{b}"))
    assert pairs == expect
    # fluid points beyond the shell: no load (pressure) and no motion (the wall above the top is rigid)
    assert all(lk.outside == "zero" for lk in asm.links)


@pytest.mark.parametrize("naming", ["plain", "harmonic"])
def test_default_harmonics_are_the_fluids(tmp_path, naming):
    asm = build(load_scenario(write(tmp_path, harmonics=""), [f'fluid.naming="{naming}"']))
    sh = next(c for c in asm.components if c.name == "structure")
    assert isinstance(sh, HarmonicShell) and sh.harmonics == (0, 1, 2)


def test_a_harmonic_beyond_a_self_naming_fluid_exits_2(tmp_path, capsys):
    path = write(tmp_path, harmonics="harmonics = 3")
    code = main(["validate", str(path), "--set", 'fluid.naming="harmonic"'])
    err = capsys.readouterr().err
    assert code == 2 and "structure.harmonics" in err and "wall_pressure_outer_c3" in err, err


def wet_reference(sh, n, m):
    """Harmonic ``n`` of ``sh`` with the pointwise added mass ``m`` on both families: the wet
    frequencies of ``K x = omega^2 (M + m (L_c G_c + L_s G_s)) x`` (rad/s, ascending; the
    toy's added-mass operator, linear pressure interpolation against nodal w, is not symmetric:
    for n >= 1 the two families' degenerate pairs become complex pairs, the lowest within
    2e-5 (n = 1), 9e-6 (n = 2) of real; real parts kept) and the added-mass matrix."""
    part = sh.parts[n]
    Ma = np.zeros((part.n_dofs, part.n_dofs))
    for fam in ("A", "B") if n else ("A",):
        L, G = part.family_operators(fam)
        Ma += m * (L @ G).toarray()
    lam = sla.eigvals(part.K.toarray(), part.M.toarray() + Ma)
    lam = lam[np.argsort(lam.real)]
    assert np.all(np.abs(lam[:4].imag) < 1e-4 * lam[:4].real)
    return np.sqrt(lam.real), Ma


def monolithic(K, M, v0, dt, steps):
    """Average acceleration on the unsplit wet system ``M a + K d = 0`` from ``d = 0``, ``v = v0``
    (then ``a = 0``): the displacements after each step (rows)."""
    lu = sla.lu_factor(M + 0.25 * dt * dt * K)
    d, v, a, out = np.zeros_like(v0), v0.copy(), np.zeros_like(v0), []
    for _ in range(steps):
        dp = d + dt * v + 0.25 * dt * dt * a
        a_new = sla.lu_solve(lu, -K @ dp)
        d, v, a = dp + 0.25 * dt * dt * a_new, v + 0.5 * dt * (a + a_new), a_new
        out.append(d.copy())
    return np.array(out)


def start(path):
    asm = build(load_scenario(path))
    master = asm.master
    sh = next(c for c in asm.components if c.name == "structure")
    master.initialize(0.0)
    return asm, master, sh


def test_coupled_free_vibration_is_the_wet_system_harmonic_by_harmonic(tmp_path):
    asm, master, sh = start(write(tmp_path))
    v0 = np.zeros(sh.n_dofs)
    Ma = np.zeros((sh.n_dofs, sh.n_dofs))
    for n in (0, 1, 2):
        w, Ma_n = wet_reference(sh, n, M_ADDED[n])
        dry, phi = sh.natural_frequencies(2, harmonic=n)
        # the single-DOF answer from the dry mode (mass-normalised phi) and the added mass,
        # omega_dry / sqrt(1 + phi Ma phi), is the wet frequency to 0.3 %: measured dry -> wet
        # (single-DOF) 1062.29 -> 904.14 (905.94) Hz for n = 0, 721.50 -> 658.69 (659.18) for
        # n = 1, 438.71 -> 412.24 (412.26) for n = 2 (the mode shape barely changes)
        sdof = dry[0] / np.sqrt(1.0 + phi[:, 0] @ Ma_n @ phi[:, 0])
        assert w[0] < dry[0] and abs(sdof / w[0] - 1.0) < 3e-3, (n, dry[0], w[0], sdof)
        sl = sh.dof_slices[n]
        v0[sl] = 1e-3 * phi[:, 0] / np.abs(sh.parts[n].G @ phi[:, 0]).max()  # 1 mm/s peak
        if n:
            # ... plus the lowest mode of the s family's pair for n >= 1 (the pair is degenerate)
            v0[sl] += 0.5e-3 * phi[:, 1] / np.abs(sh.parts[n].family_operators("B")[1] @ phi[:, 1]).max()
        Ma[sl, sl] = Ma_n
    sh.set_initial_conditions(velocity=v0)
    steps = 100  # 2 ms: 1.4 periods of the wet n = 1 mode, 0.9 of n = 2 (the pairs' lowest)
    ref = monolithic(sh.K.toarray(), sh.M.toarray() + Ma, v0, DT, steps)
    got, want = [], []
    for k in range(steps):
        st = master.step(DT)
        # the model-based accelerator with the exact Jacobians of both linear components (the
        # shell's per-harmonic blocks, the toy's -m_n I) converges at the first update
        assert st.converged and st.iterations <= 3
        want.append(sh.field_values(ref[k]))
        got.append({name: sh.get_output(name) for name in want[-1]})
    for name in want[0]:
        g = np.array([x[name] for x in got])
        e = np.array([x[name] for x in want])
        # the converged implicit coupling is the monolithic Newmark solution of the wet system,
        # to the coupling tolerance (relative change 1e-12): measured 5e-13 of the peak (c1)
        assert np.abs(g - e).max() < 1e-9 * np.abs(e).max(), name
        assert np.abs(e).max() > 1e-10  # every field moves


def test_harmonic_fields_round_trip_through_a_checkpoint_bit_for_bit(tmp_path):
    path = write(tmp_path)
    _, master, sh = start(path)
    v0 = np.linspace(0.0, 1e-3, sh.n_dofs)
    sh.set_initial_conditions(velocity=v0)
    for _ in range(20):
        master.step(DT)
    blob = {k: encode_state(v) if k == "components" else v for k, v in master.save_checkpoint().items()}
    ref = []
    for _ in range(20):
        master.step(DT)
        ref.append({f.name: sh.get_output(f.name) for f in sh.interface() if f.direction.value == "output"})
    # a fresh build, restored from the serialised checkpoint (the recorder's codec)
    _, master2, sh2 = start(path)
    master2.load_checkpoint({k: decode_state(v) if k == "components" else v for k, v in blob.items()})
    for k in range(20):
        master2.step(DT)
        for name, val in ref[k].items():
            assert np.array_equal(sh2.get_output(name), val), (k, name)
    assert len(ref[0]) == 3 * 5  # displacement, velocity, acceleration of c0, c1, s1, c2, s2


def _exit2(path, capsys, *keys):
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 2, err
    for k in keys:
        assert k in err, err
    return err


def test_a_harmonic_beyond_the_fluids_resolution_exits_2(tmp_path, capsys):
    err = _exit2(write(tmp_path, harmonics="harmonics = 3"), capsys, "structure.harmonics", "wall_pressure_outer_c3")
    assert "beyond" in err


def test_a_missing_family_exits_2(tmp_path, capsys):
    # the wall's s family has no fluid field to couple to: said with the fields the fluid does have
    err = _exit2(write(tmp_path, families=("c",)), capsys, "structure.harmonics", "wall_pressure_outer_s1")
    assert "(family s)" in err and "its wall_pressure_outer fields: c0, c1, c2" in err


def test_a_one_harmonic_fluid_with_harmonics_exits_2(tmp_path, capsys):
    path = tmp_path / "one.toml"
    path.write_text(
        """
[run]
t_end = 0.01
dt = 0.001
[fluid]
model = "linear"
geometry = "cylinder"
radius = 0.508
depth = 0.3
mesh = { nx = 4, nz = 4 }
wall_height = 0.5207
[structure]
model = "shell"
material = { E = 7e10, nu = 0.3, density = 2700.0 }
thickness = 0.001
harmonics = 1
"""
    )
    err = _exit2(path, capsys, "structure.harmonics", "wall_pressure_outer_c0")
    assert "one harmonic" in err


def test_harmonic_and_harmonics_together_exit_2(tmp_path, capsys):
    """Each exits 2 naming the key and saying why (not merely some problem at that key)."""
    err = _exit2(write(tmp_path, harmonics="harmonics = 2\nharmonic = 1"), capsys, "structure.harmonic")
    assert "not both" in err
    err = _exit2(write(tmp_path, harmonics="harmonics = [1, -1]", name="b.toml"), capsys, "structure.harmonics")
    assert "must be an integer N (0..N) or a list of integers >= 0, got [1, -1]" in err
    err = _exit2(
        write(tmp_path, harmonics='harmonics = 2\nfamilies = "single"', name="c.toml"), capsys, "structure.families"
    )
    assert "both Fourier families are always kept" in err


RUN_EXTRA = """
[excitation]
surge = { type = "harmonic", quantity = "acceleration", amplitude = 1.0, frequency = 200.0 }
"""


def test_cosim_run_and_restart_with_harmonic_fields(tmp_path):
    # the whole application: recorder (monitors per harmonic, snapshots), checkpoints, restart
    path = write(tmp_path, harmonics="harmonics = 2\nmonitor_points = { top = 0.5207 }", extra=RUN_EXTRA)
    common = ["run.checkpoint_interval=10", "run.snapshot_interval=5"]
    full = run(load_scenario(path, [*common, "run.t_end=8e-4"]), tmp_path / "full.h5", progress=False)
    part = run(load_scenario(path, [*common, "run.t_end=5e-4"]), tmp_path / "part.h5", progress=False)
    assert full.ok and part.ok and full.steps == 40 and part.steps == 25
    cont = restart(part.path, ["run.t_end=8e-4"], progress=False)
    assert cont.ok and cont.restarted_from == 20 and cont.steps == 40
    with Results(full.path) as a, Results(cont.path) as b:
        names = a.monitor_names()
        assert {"structure.top", "structure.top_c1", "structure.top_s1", "structure.top_c2"} <= set(names)
        for name in names:  # the state is restored bit for bit
            np.testing.assert_array_equal(a.f["monitors"][name][:], b.f["monitors"][name][:], err_msg=name)
        # surge loads family c of n = 1 only (an angle-ply wall: s answers through the coupling
        # terms); theta = 0 is the sum of the c amplitudes
        top = {k: a.f["monitors"][f"structure.top{k}"][:] for k in ("", "_c0", "_c1", "_s1", "_c2", "_s2")}
        assert np.abs(top["_c1"]).max() > 0 and np.abs(top["_s1"]).max() > 1e-6 * np.abs(top["_c1"]).max()
        assert not np.abs(top["_c2"]).any() and not np.abs(top["_s2"]).any()
        np.testing.assert_array_equal(top[""], top["_c0"] + top["_c1"] + top["_c2"])
