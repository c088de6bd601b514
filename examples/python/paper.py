"""The paper's two-point case (Sec. 4, Figs. 6 and 7) from Python: solve and simulate
robots/scenarios/planar8_two_point.toml under the method and under active stiffness, and
plot each point's response. The Rust CLI draws the same run as response.svg:

    pip install './crates/python[examples]'   # the module, matplotlib and mujoco, pinned
    python examples/python/paper.py [out.png]
    multipoint simulate robots/scenarios/planar8_two_point.toml --out out/two_point
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import multipoint as mp

scenario = mp.Scenario.load(Path(__file__).resolve().parents[2] / "robots/scenarios/planar8_two_point.toml")
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for ax, method in zip(axes, ["paper", "active-stiffness"]):
    report, run = scenario.solve(method), scenario.simulate(method)
    for i, name in enumerate(run["points"]):
        for row, axis in enumerate("xy"):
            ax.plot(run["time"], 100 * run["displacement"][:, i, row], label=f"{name} {axis}")
        print(f"{method:>16} {name:>9}: final displacement {100 * run['displacement'][-1, i, :2]} cm")
    ax.set(title=f"{method} (bounded: {report['bounded']})", xlabel="time [s]",
           ylabel="displacement in the point's frame [cm]")
    ax.legend()
fig.tight_layout()
out = sys.argv[1] if len(sys.argv) > 1 else "paper_two_point.png"
fig.savefig(out, dpi=120)
print(f"wrote {out}")
