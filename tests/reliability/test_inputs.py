"""Bad input ends in a message and exit code 2, never a traceback or a half-written file
(docs/scenarios.md, section Validation; docs/cli.md): control characters in every string key,
values that overflow downstream, a phantom component, and what a run says while it runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import pytest
from reliability_testlib import ROOT, TUBE, TUBE_SHORT, cosim

from cosim.app.scenario import load_scenario
from cosim.errors import ScenarioError

SCENARIOS = [
    TUBE,
    ROOT / "scenarios" / "example5_crossply_linear.toml",
    ROOT / "scenarios" / "example1_flexible_walls_linear.toml",
    ROOT / "scenarios" / "example2_pitch_linear.toml",
]


def _string_keys(node, path=""):
    """Key paths (``--set`` syntax) of every string value of a resolved scenario."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _string_keys(v, f"{path}.{k}" if path else k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _string_keys(v, f"{path}[{i}]")
    elif isinstance(node, str):
        yield path


def _cases():
    out = []
    for s in SCENARIOS:
        r = load_scenario(s).resolved
        for key in _string_keys(r):
            if key.endswith(".name") and key.startswith(("component[", "link[")):
                continue  # renaming a component breaks its links first; the name pattern refuses it anyway
            out.append((s, key))
    return out


CASES = _cases()


def test_the_walk_finds_the_string_keys():
    keys = {k for _, k in CASES}
    assert {
        "run.title",
        "run.description",
        "coupling.accelerator.type",
        "fluid.geometry",
        "structure.model",
        "structure.walls[0]",
        "component[0].model",
        "link[0].source",
        "probes.p_mid.component",
    } <= keys
    assert len(CASES) > 60


@pytest.mark.parametrize("scenario, key", CASES, ids=[f"{s.stem}:{k}" for s, k in CASES])
def test_control_characters_in_every_string_key(scenario, key):
    # a NUL, and an escape character (the other control characters take the same path)
    for char in ("\\u0000", "\\u001b"):
        assert _refused(scenario, key, f'"x{char}y"') in ("at the key", "as an override")


def _refused(scenario, key, value):
    """The override is refused naming the key and the reason: the control character, reported under
    the key itself (or the key path of a list element); or, for an element of a list the file does
    not give (a resolved default such as ``structure.ends[0]``), the override itself, which cannot be
    applied (measured: 276 of the 280 cases the first way, the 4 ``structure.ends`` ones the second)."""
    with pytest.raises(ScenarioError) as e:
        load_scenario(scenario, [f"{key}={value}"])
    problems = e.value.problems
    at_key = [r for p, r in problems if p == key or p.startswith(key.split("[")[0])]
    if at_key:
        assert any("control character" in r for r in at_key), (key, problems)
        return "at the key"
    assert any(p.startswith(f"--set {key}=") and "no element" in r for p, r in problems), (key, problems)
    return "as an override"


def test_a_nul_in_the_title_is_exit_2_naming_the_key(tmp_path):
    code, _, err = cosim("run", TUBE, "--set", 'run.title="a\\u0000b"', "-o", tmp_path / "r.h5", "-q")
    assert code == 2 and "run.title: contains the control character '\\x00'" in err
    assert not (tmp_path / "r.h5").exists()
    # tabs and line breaks are fine (a description is free text)
    code, _, err = cosim(
        "run",
        TUBE,
        *(f"--set={s}" for s in TUBE_SHORT),
        "--set",
        'run.description="two\\nlines\\tand a tab"',
        "-o",
        tmp_path / "r.h5",
        "-q",
    )
    assert code == 0, err


def test_values_that_overflow_downstream_are_refused_by_validate():
    code, _, err = cosim("validate", ROOT / "scenarios" / "example1_linear.toml", "--set", "fluid.width=1e300", "-q")
    assert code == 2 and "fluid: model 'linear': building from these parameters overflows" in err
    assert "RuntimeWarning" not in err  # no numpy warnings on the way


def test_a_component_that_does_not_exist_is_named():
    code, _, err = cosim(
        "validate", ROOT / "scenarios" / "example1_linear.toml", "--set", "component.nope.parameters.cells=5"
    )
    assert code == 2
    assert "no component 'nope': the scenario has no [[component]] tables" in err and "component[0]" not in err
    code, _, err = cosim("validate", TUBE, "--set", "component.nope.parameters.cells=5")
    assert code == 2 and "no component 'nope' (indices 0..1; names: flow, wall)" in err


def test_progress_in_a_log_is_a_line_every_10_percent(tmp_path):
    code, out, err = cosim("run", TUBE, *(f"--set={s}" for s in TUBE_SHORT), "-o", tmp_path / "r.h5")
    assert code == 0
    assert "\r" not in err  # no carriage-return frames in a log
    lines = [ln for ln in err.splitlines() if "coupling iterations per step" in ln]
    assert [re.search(r"(\d+) %", ln).group(1) for ln in lines] == [str(p) for p in range(10, 101, 10)]
    assert "Completed" in out


def test_the_linear_model_says_once_when_it_leaves_its_range(tmp_path):
    """The issue's case: a linear model driven far outside its range (El Centro scaled by 1e6 gave
    1576 m of wall elevation in a 1.6 m tank without a word); here the paper's Example 1 surge
    amplitude times 1000."""
    out = tmp_path / "far.h5"
    code, stdout, err = cosim(
        "run",
        ROOT / "scenarios" / "example1_linear.toml",
        "--set",
        "run.t_end=1.0",
        "--set",
        "excitation.surge.amplitude=2.0",
        "-o",
        out,
    )
    assert code == 0, err
    assert err.count("LinearRangeWarning") == 1 and "left its range" in err
    assert "Warning: component 'fluid': the linear free-surface model left its range" in stdout
    with h5py.File(out) as f:
        warnings = json.loads(f.attrs["warnings"])
    assert len(warnings) == 1 and warnings[0]["category"] == "LinearRangeWarning"
    assert 0 < warnings[0]["time"] <= 1.0
    # the paper's amplitude stays in range: nothing is said
    out = tmp_path / "paper.h5"
    code, _, err = cosim("run", ROOT / "scenarios" / "example1_linear.toml", "-o", out, "-q")
    assert code == 0 and "LinearRangeWarning" not in err
    with h5py.File(out) as f:
        assert json.loads(f.attrs["warnings"]) == []


def test_the_thresholds_are_the_documented_ones():
    from components.fluid.component import LINEAR_RANGE

    text = " ".join((Path(ROOT) / "docs" / "fluid.md").read_text().split())
    assert LINEAR_RANGE == {"elevation_depth_ratio": 0.1, "slope": 0.1}
    assert "the first time either exceeds 0.1" in text
