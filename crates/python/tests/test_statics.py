"""`Scenario.statics` against `multipoint statics --json` on every shipped scenario and
method: the same keys and values (the same Rust code on the same inputs, so equal bit for
bit; only `seconds`, the wall time of each run, differs), and the CLI's exit status
saying what `converged` says."""

import json
import subprocess

import numpy as np
import pytest

import multipoint as mp
from conftest import REPO, SCENARIOS, cli_binary
from test_solve import same


def cli_statics(path, *args):
    """The CLI's statics report and whether it exited successfully (it prints the report
    before exiting non-zero when no equilibrium is found)."""
    out = subprocess.run([cli_binary(), "statics", str(path), *args, "--json"],
                         capture_output=True, text=True, cwd=REPO)
    return json.loads(out.stdout), out.returncode == 0


@pytest.mark.parametrize("method", mp.METHODS)
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_statics_equals_the_cli_json(path, method):
    report = mp.Scenario.load(path).statics(method)
    cli, ok = cli_statics(path, "--method", method)
    assert ok == report["converged"], (path.stem, report["failure"])
    for r in (report, cli):
        assert r["seconds"] >= 0.0
        del r["seconds"]
    same(report, cli, path.stem)


def test_scale_and_contact_reach_the_solve():
    path = REPO / "robots" / "scenarios" / "planar8_obstacle.toml"
    scenario = mp.Scenario.load(path)
    half = scenario.statics(scale=0.5, contact=False)
    cli, _ = cli_statics(path, "--scale", "0.5", "--no-contact")
    assert half["scale"] == 0.5 and half["contact"] is False
    del half["seconds"], cli["seconds"]
    same(half, cli, "planar8_obstacle at half force, no contact")
    # Without a force there is nothing to move the points: the equilibrium is the start.
    rest = scenario.statics(scale=0.0)
    assert rest["converged"]
    for p in rest["points"]:
        assert np.abs(p["displacement"]).max() == 0.0, p


def test_a_bad_scale_raises():
    scenario = mp.Scenario.load(SCENARIOS[0])
    with pytest.raises(mp.Error, match="scale must be finite"):
        scenario.statics(scale=float("nan"))
