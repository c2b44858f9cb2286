#!/usr/bin/env python3
"""Figs. 7-9 of the paper: image partition with dynamic data distribution.

Runs deltacast-sim for slab, shaft and block image-lattice subsets of a 64^3 data set under small
rotations and counts the data points that cross subset boundaries; writes
results/fig07_09_image_partition.{csv,md,png}. The Markdown file carries the machine, the commands,
the tables, the plot and the paper's findings with computed checks.

Usage: scripts/fig07_09_image_partition.py [--sim build/src/sim/deltacast-sim] [--out results]
"""

import argparse
import csv
import io
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
NAME = "fig07_09_image_partition"
DATA = 64
ANGLES = "0:10:0.5"
NS = [2, 4, 8, 16, 32, 64]
# Blocks also at 27 = 3x3x3; the balanced n (square shafts, cubic blocks) are the ones whose
# trend with n is not muddled by the factorization.
N_BY_SHAPE = {"slab": NS, "shaft": NS, "block": [2, 4, 8, 16, 27, 32, 64]}
BALANCED = {"shaft": [4, 16, 64], "block": [8, 27, 64]}
SHAPES = ["slab", "shaft", "block"]
ROTATIONS = ["1d", "2d", "3d"]
FIGURE = {"slab": "Fig. 7", "shaft": "Fig. 8", "block": "Fig. 9"}


def run_sim(sim: Path, args: list) -> list:
    done = subprocess.run([str(sim)] + args, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        sys.exit(f"{NAME}: deltacast-sim failed: {done.stderr.strip()}")
    return list(csv.DictReader(io.StringIO(done.stdout)))


def yes_no(flag) -> str:
    return "yes" if flag else "no"


def fmt_list(values) -> str:
    return ", ".join(f"{v:.0f}" for v in values)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim", type=Path, default=ROOT / "build" / "src" / "sim" / "deltacast-sim",
                        help="the deltacast-sim executable")
    parser.add_argument("--out", type=Path, default=ROOT / "results", help="results folder")
    args = parser.parse_args()
    if not args.sim.is_file():
        sys.exit(f"{NAME}: {args.sim} is not built: build the deltacast-sim target or give --sim")
    args.out.mkdir(parents=True, exist_ok=True)

    started = time.monotonic()
    rows, commands = [], []
    runs = [(s, n, r) for s in SHAPES for n in N_BY_SHAPE[s] for r in ROTATIONS]
    # Rotation about the slab normal, for the paper's "no redistribution" statement.
    runs += [("slab", n, "y") for n in NS]
    for shape, n, rot in runs:
        opts = ["image", "--subsets", shape, "--n", str(n), "--rotation", rot, "--angles", ANGLES,
                "--data", str(DATA)]
        commands.append("deltacast-sim " + " ".join(opts))
        rows += run_sim(args.sim, opts)
    elapsed_s = time.monotonic() - started

    csv_path = args.out / f"{NAME}.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    # per_node[(shape, n, rot)], adjacent[...] (points moving to adjacent subsets only, per node),
    # beyond[...] (points moving beyond adjacent subsets, total)
    per_node, adjacent, beyond, counts = {}, {}, {}, {}
    for r in rows:
        key = (r["subsets"], int(r["n"]), r["rotation"])
        n = int(r["n"])
        per_node.setdefault(key, []).append(float(r["per_node"]))
        adjacent.setdefault(key, []).append((int(r["moved"]) - int(r["beyond_adjacent"])) / n)
        beyond.setdefault(key, []).append(int(r["beyond_adjacent"]))
        counts[(r["subsets"], n)] = r["counts"]
    angles = np.array([float(r["angle_deg"]) for r in rows if (r["subsets"], r["n"], r["rotation"])
                       == ("slab", "2", "1d")])
    per_node = {k: np.array(v) for k, v in per_node.items()}
    adjacent = {k: np.array(v) for k, v in adjacent.items()}
    beyond = {k: np.array(v) for k, v in beyond.items()}
    last = len(angles) - 1
    at5 = int(np.argmin(np.abs(angles - 5.0)))

    # ---- plot
    fig, grid = plt.subplots(2, 2, figsize=(14, 10.5))
    axes = grid.flatten()
    styles = {"1d": "-", "2d": "--", "3d": ":"}
    for ax, shape in zip(axes, SHAPES):
        ns = N_BY_SHAPE[shape]
        for colour, n in zip(plt.cm.viridis(np.linspace(0.0, 0.9, len(ns))), ns):
            for rot in ROTATIONS:
                ax.plot(angles, per_node[(shape, n, rot)], styles[rot], color=colour,
                        label=f"n={n} ({counts[(shape, n)]})" if rot == "1d" else None)
        ax.set_title(f"{FIGURE[shape]}: {shape} subsets (— 1D, -- 2D, ··· 3D)")
        ax.set_xlabel("rotation angle (degrees)")
        ax.set_ylabel("average per-node redistribution size (points)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[3]
    for colour, n in zip(plt.cm.viridis(np.linspace(0.0, 0.9, len(NS))), NS):
        ax.plot(angles, per_node[("slab", n, "1d")], "-", color=colour, label=f"n={n}, all moves")
        ax.plot(angles, adjacent[("slab", n, "1d")], "--", color=colour, label=f"n={n}, to adjacent")
    ax.set_title("Fig. 7 detail: slabs, 1D, all moves vs moves to adjacent slabs")
    ax.set_xlabel("rotation angle (degrees)")
    ax.set_ylabel("average per-node redistribution size (points)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.suptitle(f"Image partition, dynamic data: {DATA}^3 points crossing image-lattice subset "
                 "boundaries (counts from deltacast-sim)")
    fig.tight_layout()
    png_path = args.out / f"{NAME}.png"
    fig.savefig(png_path, dpi=100)

    # ---- checks of the paper's findings (Sec. 4.2.1 and 4.2.2)
    checks = []
    s2, s16 = per_node[("slab", 2, "1d")], per_node[("slab", 16, "1d")]
    for i in (at5, last):
        ratio = s16[i] / s2[i]
        checks.append(
            f"slabs, 1D at {angles[i]:g}°: the average roughly doubles from 2 to 16 nodes: "
            f"**{yes_no(1.5 <= ratio <= 2.5)}** ({s2[i]:.0f} -> {s16[i]:.0f} points, x{ratio:.2f}; "
            "(n-1)/n predicts x1.88)")
    s8 = per_node[("slab", 8, "1d")]
    r = s16[at5] / s8[at5]
    checks.append(
        f"slabs, 1D: for large n the average stays about constant (8 -> 16 nodes at "
        f"{angles[at5]:g}°, within 15%): **{yes_no(0.85 <= r <= 1.15)}** ({s8[at5]:.0f} -> "
        f"{s16[at5]:.0f}, x{r:.2f})")
    s32, s64 = per_node[("slab", 32, "1d")], per_node[("slab", 64, "1d")]
    checks.append(
        f"slabs, 1D, n = 32 and 64 (slabs 2 and 1 voxels thick): the average drops "
        f"({s16[at5]:.0f}, {s32[at5]:.0f}, {s64[at5]:.0f} points at {angles[at5]:g}° for n = 16, 32, "
        "64), not constant: the rotation moves points across several thin slabs and each point is "
        "counted once, so the count saturates (the paper's *beyond adjacent regions* effect, here "
        "at smaller angles for the thinner slabs).")
    zero = all(np.all(per_node[("slab", n, "y")] == 0) for n in NS)
    checks.append(
        "slabs: a rotation about the axis perpendicular to the slabs (y) moves no point, for every "
        f"n and angle: **{yes_no(zero)}**")
    worse = all(np.all(per_node[("slab", n, "2d")] >= per_node[("slab", n, "1d")]) for n in NS)
    checks.append(f"slabs: the 2D rotation (about x, then z, both in the slab plane) moves at least "
                  f"as much as 1D at every n and angle: **{yes_no(worse)}**")
    ratios = [per_node[("slab", n, "3d")][last] / per_node[("slab", n, "2d")][last] for n in NS]
    checks.append(
        f"slabs: 2D is about equivalent to 3D (3D/2D at {angles[last]:g}° within 25%): "
        f"**{yes_no(all(0.75 <= q <= 1.25 for q in ratios))}** (ratios "
        + ", ".join(f"{q:.2f}" for q in ratios) + f" for n = {NS})")
    first_beyond = next((i for i in range(len(angles)) if beyond[("slab", 16, "1d")][i] > 0), None)
    if first_beyond is not None and first_beyond >= 2:
        slope = np.diff(s16) / np.diff(angles)
        before = float(np.mean(slope[:first_beyond - 1]))
        after = float(np.mean(slope[first_beyond:])) if first_beyond < len(slope) else before
        checks.append(
            f"slabs, n = 16, 1D: points start to move beyond adjacent slabs (4 voxels thick) at "
            f"{angles[first_beyond]:g}°, and from there the curve bends down (the paper's "
            f"*downward curve in the sixteen node case*): **{yes_no(after < 0.9 * before)}** "
            f"(growth {before:.0f} points/degree before, {after:.0f} after)")
    else:
        checks.append("slabs, n = 16, 1D: no point moves beyond adjacent slabs in this angle range, "
                      "so the paper's downward curve cannot show: **no**")
    for shape in ("shaft", "block"):
        for rot in ROTATIONS:
            ns = BALANCED[shape]
            vals = [per_node[(shape, n, rot)][last] for n in ns]
            every = N_BY_SHAPE[shape]
            all_vals = [per_node[(shape, n, rot)][last] for n in every]
            checks.append(
                f"{shape}s, {rot.upper()} at {angles[last]:g}°: the average decreases as n increases "
                f"over the balanced n = {ns}: **{yes_no(all(b < a for a, b in zip(vals, vals[1:])))}** "
                f"({fmt_list(vals)}); over every n = {every}: "
                f"{yes_no(all(b < a for a, b in zip(all_vals, all_vals[1:])))} ({fmt_list(all_vals)})")
        order = all(np.all(per_node[(shape, n, "1d")][1:] <= per_node[(shape, n, "3d")][1:])
                    for n in N_BY_SHAPE[shape])
        checks.append(
            f"{shape}s: 1D is the least and 3D the most redistribution at every n and angle: "
            f"**{yes_no(order)}**")
    checks.append(
        "Where the trend with n breaks here: a rotation about x only moves points across the cuts "
        "along y, so shafts and blocks whose count along y stays the same while n doubles "
        "(shafts 2x2 -> 4x2, blocks 2x2x2 -> 4x2x2) halve their 1D per-node average and then "
        "regain it; the balanced counts (square shafts, cubic blocks) decrease steadily.")
    b8, b64 = per_node[("block", 8, "3d")][last], per_node[("block", 64, "3d")][last]
    checks.append(
        f"blocks, 3D at {angles[last]:g}°: going from 8 to 64 nodes divides the average by about 3 "
        f"(the paper: *to about 1/3*): ratio {b64 / b8:.2f} ({b8:.0f} -> {b64:.0f}): "
        f"**{yes_no(0.25 <= b64 / b8 <= 0.45)}**")

    # ---- Markdown
    u = platform.uname()
    lines = ["# Figs. 7-9: image partition with dynamic data distribution", ""]
    lines += [
        f"- machine: `{u.system} {u.node} {u.release} {u.version} {u.machine}`, nproc "
        f"{os.cpu_count()}",
        f"- data {DATA}^3 points (voxel centres), turned about the volume centre by the angle on "
        "the abscissa; the image lattice is the screen-aligned cube cut into n subsets; a point "
        "whose subset after the rotation differs from its subset before counts as redistribution. "
        "Points turned out of the lattice stay with the outermost subset along that axis.",
        "- every figure is a count from the simulation (deltacast-sim); no clock is involved. "
        f"The whole sweep took {elapsed_s:.1f} s here.",
        "- per-node size = points that change subset / n. *Adjacent*: each subset index changes by "
        "at most one (the paper's adjacent nodes on a matching mesh); the CSV also has the points "
        "moving beyond adjacent subsets and the most points leaving one subset.",
        "- subsets (x right, y up, z toward the viewer): slabs 1 x n x 1 (stacked along y), shafts "
        "a x b x 1 (columns along the view axis z, a >= b near square), blocks the renderer's "
        f"near-cubic a x b x c; n = {NS} (blocks also 27).",
        "- rotations: 1D = about x (an axis lying in the plane of the slabs); 2D = about x, then "
        "about z (both in the slab plane: the paper's slab worst case); 3D = about x, then y, then "
        "z; for slabs also about y (perpendicular to the slabs).",
        f"- files: `{csv_path.name}` (every row), `{png_path.name}`",
        "",
        "<details><summary>commands</summary>",
        "",
        "```",
        *commands,
        "```",
        "</details>",
        "",
        f"![Figs. 7-9]({png_path.name})",
        "",
        "## The paper's findings (Sec. 4.2.1) and this run",
        "",
    ]
    lines += [f"- {c}" for c in checks]
    lines.append("")
    shown = [i for i, a in enumerate(angles) if float(a).is_integer()]
    for shape in SHAPES:
        for rot in ROTATIONS:
            lines += [f"## {FIGURE[shape]}: {shape}s, {rot.upper()} rotation, per-node "
                      "redistribution size (points)", ""]
            lines.append("| angle (°) | " + " | ".join(
                f"n={n} ({counts[(shape, n)]})" for n in N_BY_SHAPE[shape]) +
                " | beyond adjacent, n=16 (total) |")
            lines.append("|---:|" + "---:|" * (len(N_BY_SHAPE[shape]) + 1))
            for i in shown:
                lines.append(f"| {angles[i]:g} | " + " | ".join(
                    f"{per_node[(shape, n, rot)][i]:.0f}" for n in N_BY_SHAPE[shape]) +
                    f" | {beyond[(shape, 16, rot)][i]} |")
            lines.append("")
    md_path = args.out / f"{NAME}.md"
    md_path.write_text("\n".join(lines))
    print(f"wrote {csv_path}, {md_path}, {png_path} ({elapsed_s:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
