"""The simulation result's replay page: `run.replay_html(path)` writes the page
`multipoint simulate` writes (the same scene: both come from the facade's
`Scenario::replay_scene`; the wheel and the CLI are built with different optimisation, so
the numbers are compared by structure, not bit for bit), `_repr_html_` embeds it for
Jupyter, and the result still reads as the mapping it was."""

import json
import re
import subprocess

import multipoint
from conftest import REPO, ROBOTS, cli_binary

SCENE = re.compile(r'<script type="application/json" id="scene">(.*?)</script>', re.S)


def scene_of(html):
    m = SCENE.search(html)
    assert m, "the page embeds the scene"
    return json.loads(m.group(1))


def test_replay_html_is_the_cli_page(tmp_path):
    path = ROBOTS / "scenarios" / "planar8_obstacle.toml"
    run = multipoint.Scenario.load(str(path)).simulate()
    run.replay_html(str(tmp_path / "py.html"))
    ours = scene_of((tmp_path / "py.html").read_text())
    out = subprocess.run([cli_binary(), "simulate", str(path), "--out", str(tmp_path / "cli")],
                         capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, out.stderr
    theirs = scene_of((tmp_path / "cli" / "replay.html").read_text())
    for key in ("format", "space", "warnings"):
        assert ours[key] == theirs[key], key
    assert ours["frames"]["count"] == theirs["frames"]["count"]
    for key in ("links", "obstacles", "points", "panel"):
        assert [x["name"] for x in ours[key]] == [x["name"] for x in theirs[key]], key
    # 2 s at <= 60 frames per second of simulated time, first and last sample kept.
    assert 2 <= ours["frames"]["count"] <= 2 * 60 + 1
    assert [p["name"] for p in ours["panel"]] == list(run["points"])


def test_result_is_still_a_mapping_and_displays_inline():
    run = multipoint.Scenario.load(str(ROBOTS / "scenarios" / "planar8_contact.toml")).simulate()
    assert set(run.keys()) >= {"method", "time", "q", "v", "displacement", "summary"}
    assert "time" in run and len(run) == len(run.keys()) == len(list(run))
    assert run.get("no such key", 7) == 7
    assert run.to_dict()["method"] == run["method"]
    frame = run._repr_html_()
    assert frame.startswith("<iframe srcdoc=\"<!DOCTYPE html>")
    # The page is inside one attribute: no raw double quote survives in it.
    inner = frame[len('<iframe srcdoc="'):frame.index('" style=')]
    assert '"' not in inner and "&quot;" in inner
