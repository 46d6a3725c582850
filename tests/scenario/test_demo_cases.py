"""The demo (`make demo`, scripts/demo.py) names shipped scenarios that validate, and it
runs only cases whose default resolution docs/verification.md shows converged: the
paper-density Example 5 walls (dt 0.000625 s, minutes per run) stay out of it."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from cosim.app.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def _demo():
    spec = importlib.util.spec_from_file_location("demo", ROOT / "scripts" / "demo.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_demo_case_is_a_valid_shipped_scenario():
    demo = _demo()
    assert set(demo.RECORD_CASES) <= set(demo.CASES)
    for case in demo.CASES:
        sc = load_scenario(ROOT / "scenarios" / f"{case}.toml")
        # the demo's budget: about a minute and a half in all on two cores; no case above 3000 steps
        run = sc.resolved["run"]
        assert run["t_end"] / run["dt"] <= 3000 + 1e-9, case
