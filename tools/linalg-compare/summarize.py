#!/usr/bin/env python3
"""The criterion medians (one or more runs) and callgrind counts as README.md's tables.

Usage: python3 summarize.py [--instructions FILE] CRITERION_DIR [CRITERION_DIR ...]

A time cell is the median of each run in µs ("run 1 / run 2"), then in brackets its ratio
to the baseline column (geometric mean over the runs). An instruction cell is thousands of
instructions per call (count.sh), then the ratio to the baseline.
"""
import json
import math
import pathlib
import sys

args = sys.argv[1:]
instructions = {}
if args[:1] == ["--instructions"]:
    for line in pathlib.Path(args[1]).read_text().splitlines():
        op, shape, kind, count = line.split()
        instructions[(op, shape, kind)] = int(count)
    args = args[2:]
runs = [pathlib.Path(a) for a in args]


def median_ns(root, group, bench):
    path = root / group / bench / "new" / "estimates.json"
    return json.loads(path.read_text())["median"]["point_estimate"]


def us(ns):
    return f"{ns / 1000:.1f}" if ns < 100_000 else f"{ns / 1000:.0f}"


def table(title, rows, methods, base, op_prefix):
    print(f"\n{title}: median µs per run" + (", then k instructions" if instructions else ""))
    print("\n| input | " + " | ".join(methods) + " |")
    print("|---|" + "---|" * len(methods))
    for label, group, shape, kind in rows:
        cells = []
        for m in methods:
            times = [median_ns(r, group, m) for r in runs]
            cell = " / ".join(us(t) for t in times)
            if m != base:
                base_times = [median_ns(r, group, base) for r in runs]
                ratio = math.exp(
                    sum(math.log(t / b) for t, b in zip(times, base_times)) / len(runs)
                )
                cell += f" ({ratio:.2f})"
            cells.append(cell)
        print(f"| {label} | " + " | ".join(cells) + " |")
    if not instructions:
        return
    counted = [m for m in methods if (op_prefix + m, shape, kind) in instructions]
    print(f"\n| input | " + " | ".join(counted) + " |")
    print("|---|" + "---|" * len(counted))
    for label, group, shape, kind in rows:
        b = instructions[(op_prefix + base, shape, kind)]
        cells = []
        for m in counted:
            n = instructions[(op_prefix + m, shape, kind)]
            cells.append(f"{n / 1000:.0f}" + ("" if m == base else f" ({n / b:.2f})"))
        print(f"| {label} | " + " | ".join(cells) + " |")


shapes = ["7x13", "13x7", "9x15", "30x134", "6x7"]
kinds = ["full", "deficient"]
table(
    "Pseudo-inverse",
    [(f"{s} {k}", f"pinv_{s}_{k}", s, k) for k in kinds for s in shapes],
    ["ours", "nalgebra_svd", "faer_svd_alloc", "faer_svd_scratch", "faer_qr_alloc", "faer_qr_scratch"],
    "ours",
    "pinv_",
)
table(
    "Full-rank factorisation",
    [(f"{s} {k}", f"full_rank_{s}_{k}", s, k) for k in kinds for s in shapes],
    ["ours", "faer_svd_alloc", "faer_svd_scratch"],
    "ours",
    "full_rank_",
)
table(
    "Symmetric eigen-decomposition",
    [("7 x 7, rank 6", "eigen_7", "7x6", "-"), ("30 x 30, rank 24", "eigen_30", "30x24", "-")],
    ["nalgebra", "faer_alloc", "faer_scratch"],
    "nalgebra",
    "eigen_",
)
