"""`[simulation] object_removed` through the Python `Scenario` (it reads the same spec as the
CLI): the object taken away at 1 s and put back at 2 s, the 10 N push at the contact going
and coming with it. The controller sees the contact lost and made again at those samples
(`summary["command"]["contact_changes"]`), the recorded contact force is zero meanwhile,
and the arm returns toward `q_d` while the object is away (the bounds of
tests/contact_loss.rs, which runs the same case)."""

import numpy as np
import pytest

import multipoint
from conftest import ROBOTS

PATH = ROBOTS / "scenarios" / "planar8_contact.toml"


def removed_scenario():
    text = PATH.read_text()
    text = text.replace("duration = 2.0", "duration = 3.0", 1).replace("damping = 0.5", "damping = 1.0", 1)
    text = text.replace("[simulation]\n", "[simulation]\nobject_removed = [{ from = 1.0, until = 2.0 }]\n", 1)
    text += "\n[command]\ntank = true\ntank_initial = 1.0\ntank_max = 5.0\n"
    return multipoint.Scenario.from_toml(text, str(PATH))


def test_object_removed_and_put_back():
    s = removed_scenario()
    run = s.simulate()
    t, q = np.asarray(run["time"]), np.asarray(run["q"])
    error = np.abs(q - np.asarray(s.q)).max(axis=1)
    window = lambda a, b: error[(t >= a) & (t < b)].max()
    pressed, late, later = window(0.9, 1.0), window(1.4, 1.6), window(1.7, 2.0)
    assert pressed > 1e-3
    assert later <= 0.5 * late + 1e-9 and later < 0.25 * pressed
    force = np.asarray(run["contact_force"])
    away = (t >= 1.0) & (t < 2.0)
    assert np.all(force[away] == 0.0) and np.abs(force[~away]).max() > 0.0
    changes = run["summary"]["command"]["contact_changes"]
    assert [c["in_contact"] for c in changes] == [False, True]
    dt = 1e-4
    assert 1.0 <= changes[0]["time"] < 1.0 + 1.5 * dt
    assert 2.0 <= changes[1]["time"] < 2.0 + 1.5 * dt


def test_a_bad_entry_names_the_key():
    text = PATH.read_text().replace("[simulation]\n", "[simulation]\nobject_removed = [{ from = 2.0, until = 1.0 }]\n", 1)
    with pytest.raises(multipoint.Error) as e:
        multipoint.Scenario.from_toml(text, str(PATH))
    assert "[simulation] object_removed" in str(e.value) and "must be after" in str(e.value)
