"""Shared paths and helpers of the Python tests (run by scripts/test after the wheel is built).

The `multipoint` binary the CLI comparisons run is $MULTIPOINT_BIN (scripts/test sets it),
else target/debug/multipoint or target/release/multipoint of this repository.
"""

import json
import os
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
ROBOTS = REPO / "robots"
SCENARIOS = sorted((ROBOTS / "scenarios").glob("*.toml"))
EXAMPLES = REPO / "examples" / "python"


def cli_binary():
    candidates = [os.environ.get("MULTIPOINT_BIN")] if os.environ.get("MULTIPOINT_BIN") else []
    candidates += [REPO / "target" / "debug" / "multipoint", REPO / "target" / "release" / "multipoint"]
    for c in candidates:
        if c and Path(c).is_file():
            return str(c)
    pytest.fail("no multipoint binary: set MULTIPOINT_BIN or run `cargo build -p multipoint-cli`")


def run_cli(*args):
    """Runs the CLI with `args`; returns its parsed JSON stdout (it must succeed)."""
    out = subprocess.run([cli_binary(), *map(str, args)], capture_output=True, text=True, cwd=REPO)
    assert out.returncode == 0, f"{args}: {out.stderr}"
    return json.loads(out.stdout)


class UrdfTree:
    """The joints of a URDF read with ElementTree (independent of both parsers under test):
    name -> (type, parent link, child link, mimic (leader, multiplier, offset) or None, limits)."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}
        self.links = [l.get("name") for l in root.findall("link")]
        for j in root.findall("joint"):
            mimic = j.find("mimic")
            limit = j.find("limit")
            self.joints[j.get("name")] = {
                "type": j.get("type"),
                "parent": j.find("parent").get("link"),
                "child": j.find("child").get("link"),
                "mimic": None if mimic is None else (
                    mimic.get("joint"), float(mimic.get("multiplier", "1")), float(mimic.get("offset", "0"))),
                "limit": None if limit is None else (float(limit.get("lower", "0")), float(limit.get("upper", "0"))),
            }
        children = {j["parent"] for j in self.joints.values()}
        has_parent = {j["child"] for j in self.joints.values()}
        self.root = next(l for l in self.links if l not in has_parent)
        self.leaves = [l for l in self.links if l not in children]


@pytest.fixture(scope="session")
def repo():
    return REPO
