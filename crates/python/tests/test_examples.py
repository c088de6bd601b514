"""The Python examples run and write their plots (their numbers are checked elsewhere:
test_solve.py, test_controller.py, test_mujoco_elbow.py)."""

import subprocess
import sys

from conftest import EXAMPLES


def run(script, *args, cwd):
    out = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)],
                         capture_output=True, text=True, cwd=cwd, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


def png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, path
    return True


def test_paper(tmp_path):
    out = run("paper.py", tmp_path / "paper.png", cwd=tmp_path)
    assert "link4_mid" in out and png(tmp_path / "paper.png")


def test_sweep_on_a_process_pool(tmp_path):
    out = run("sweep.py", "--n", 4, "--workers", 2, "--out", tmp_path / "sweep.png", cwd=tmp_path)
    assert "of 16 configurations realizable" in out
    assert png(tmp_path / "sweep.png")
    # In-process the same samples give the same summary to the last printed digit.
    local = run("sweep.py", "--n", 4, "--out", tmp_path / "local.png", cwd=tmp_path)
    assert local.splitlines()[0] == out.splitlines()[0]


def test_mujoco_elbow_prints_and_plots(tmp_path):
    out = run("mujoco_elbow.py", "--horizon", 0.2, "--out", tmp_path / "elbow.png", cwd=tmp_path)
    assert "paper:" in out and "active-stiffness:" in out and png(tmp_path / "elbow.png")
