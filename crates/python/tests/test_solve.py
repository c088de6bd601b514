"""`Scenario.solve` against `multipoint solve --json` on every shipped scenario and method:
the same keys and the same values. Both run the same Rust code on the same inputs in IEEE
double arithmetic (no fast-math, no FMA contraction), so the numbers must be equal bit for
bit, and JSON's shortest round-trip floats read back exactly: equality, not closeness."""

import numpy as np
import pytest

import multipoint as mp
from conftest import SCENARIOS, run_cli

MATRICES = ["joint_stiffness", "joint_compliance", "target_stiffness", "model_stiffness", "true_compliance"]


def same(python, cli, where):
    if isinstance(python, np.ndarray):
        assert python.dtype == np.float64 and python.ndim == 2, where
        # JSON writes non-finite numbers as null; the bindings read those as NaN.
        expected = np.array([[np.nan if x is None else x for x in row] for row in cli], dtype=float)
        assert python.shape == expected.shape, where
        assert np.array_equal(python, expected, equal_nan=True), where
    elif isinstance(python, dict):
        assert sorted(python) == sorted(cli), where
        for k in python:
            same(python[k], cli[k], f"{where}.{k}")
    elif isinstance(python, list):
        assert len(python) == len(cli), where
        for i, (a, b) in enumerate(zip(python, cli)):
            same(a, b, f"{where}[{i}]")
    else:
        assert type(python) is type(cli) and python == cli, f"{where}: {python!r} != {cli!r}"


@pytest.mark.parametrize("method", mp.METHODS)
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_solve_equals_the_cli_json(path, method):
    report = mp.Scenario.load(path).solve(method)
    cli = run_cli("solve", path, "--method", method, "--json")
    assert sorted(report) == sorted(cli)
    for key in MATRICES:
        assert report[key] is None or isinstance(report[key], np.ndarray), key
    same(report, cli, path.stem)


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_the_default_method_is_the_files(path):
    scenario = mp.Scenario.load(path)
    assert scenario.solve()["method"] == scenario.method
    assert run_cli("solve", path, "--json")["method"] == scenario.method


def test_the_paper_reproduces_its_target_on_one_point():
    # planar8_contact: one point, so the true compliance is the target C* exactly
    # (METHOD.md sec. 5: model and closed chain agree for one point).
    r = mp.Scenario.load(SCENARIOS[0].parent / "planar8_contact.toml").solve("paper")
    np.testing.assert_allclose(r["true_compliance"], np.diag([0.001, 0.005, 0.005]), rtol=0, atol=1e-12)
    assert r["realizable"] and r["bounded"] and r["stable"]
