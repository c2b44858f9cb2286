#!/usr/bin/env python3
"""Fig. 16 of the paper: frames per second for data sizes x system sizes, 256^2 isosurface views.

Each cell is deltacast rendering several frames of a view rotating about the volume, with the
paper's accelerations on (adaptive ray termination, the min/max octree and adaptive sampling),
the compute priced by the i860 node model (--node, results/node_calibration.md), and run twice:

- on the simulated Delta (scripts/delta.sh: SimGrid's SMPI, N simulated nodes on the contended
  mesh, every phase in simulated time): the main column, `simulated_fps`, with its split into
  render, redistribution, composite and gather, and the routed model's times for the same frames;
- under mpirun on this machine: the emulated fps with the network priced by the routed model
  (`emulated_fps`) and the real frame rate here (`wall_fps`), all ranks time-sliced onto its cores.

The paper's Delta figure is beside each cell; the 32^3-per-node diagonal is marked as the paper
underlines it, and the cells the node model was fitted on are marked too.

Usage: scripts/fig16_fps.py [--quick] [--no-host] [--no-simulated] [--deltacast PATH]
                            [--delta scripts/delta.sh] [--out results]
"""

import argparse
import csv
import os
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

# Fig. 16 of the paper (frames per second on the Touchstone Delta, 256^2 screen).
PAPER_FPS = {
    (64, 2): 1.8, (64, 3): 2.9, (64, 4): 2.7, (64, 5): 5.0,
    (128, 2): 1.6, (128, 3): 2.6, (128, 4): 2.5, (128, 5): 4.2, (128, 6): 5.1,
    (192, 4): 2.3, (192, 5): 4.1, (192, 6): 4.9,
}
# The cells the i860 node model's two constants were fitted on (scripts/calibrate_node.py): the
# paper's underlined 32^3-per-node diagonal.
FITTED = [(64, 2), (128, 4), (192, 6)]
DEFAULT_WIRE = "unorm8"
WITHIN = 0.30  # the goal: cells within 30 % of the paper


def supported_flags(binary: Path) -> set:
    text = subprocess.run([str(binary), "--help"], capture_output=True, text=True).stdout
    return {flag for flag in ("--octree", "--adaptive") if flag in text}


def mean_ms(frames, get) -> float:
    return 1e3 * dr.mean(get(f) for f in frames)


def phase_max(name):
    return lambda f: f["phases"][name]["wall_s"]["max"]


def simulated_cell(args, n: int, options: list) -> dict:
    report, real_s = dr.run_simulated(args.delta, n, options)
    frames = report["frames"][1:]  # the same views as the host run's (its first frame warms up)
    return {
        "simulated_fps": len(frames) / sum(f["emulated_s"] for f in frames),
        "simulated_render_ms": mean_ms(frames, phase_max("render")),
        "simulated_redistribution_ms": mean_ms(frames, phase_max("redistribute")),
        "simulated_composite_ms": mean_ms(frames, phase_max("composite")),
        "simulated_gather_ms": mean_ms(frames, phase_max("gather")),
        "routed_redistribution_ms": mean_ms(frames, lambda f: f["delta_redistribution"]["routed_s"]),
        "routed_gather_ms": mean_ms(frames, lambda f: f["delta_gather"]["routed_s"]),
        "simulated_real_s": real_s,
        "simulated_frames": len(report["frames"]),
    }


def host_cell(args, n: int, options: list) -> dict:
    report = dr.run_deltacast(args.deltacast, n, options)
    frames = report["frames"][1:]  # the first frame warms caches and MPI connections
    return {
        "emulated_fps": len(frames) / sum(f["emulated_s"] for f in frames),
        "wall_fps": len(frames) / sum(f["frame_wall_s"] for f in frames),
        "render_cpu_max_ms": mean_ms(frames, lambda f: f["phases"]["render"]["cpu_s"]["max"]),
        "network_ms": mean_ms(frames, lambda f: f["emulated_s"] - f["phases"]["render"]["charged_s"]["max"]
                              - f["phases"]["composite"]["charged_s"]["max"]),
        "network_source": frames[0]["network_time_source"],
        "render_charged_max_ms": mean_ms(frames, lambda f: f["phases"]["render"]["charged_s"]["max"]),
    }


def error(fps: float, paper) -> str:
    return "" if paper == "" or fps == "" else f"{100.0 * (fps / paper - 1.0):+.0f} %"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="64^3 and 128^3 on 2^3 and 3^3 ranks only")
    ap.add_argument("--deltacast", type=Path, default=dr.default_binary())
    ap.add_argument("--delta", type=Path, default=dr.default_delta(),
                    help="the simulated Delta's launcher (scripts/delta.sh, which builds it once)")
    ap.add_argument("--out", type=Path, default=None,
                    help="folder for the table, CSV and plot (results/; results/quick/ with --quick)")
    ap.add_argument("--frames", type=int, default=4, help="frames averaged per cell (one more is run)")
    ap.add_argument("--data", default=None, help="comma-separated cube edges, e.g. 64,128,192")
    ap.add_argument("--systems", default=None, help="comma-separated system edges, e.g. 2,3,4,5,6")
    ap.add_argument("--node", default="i860",
                    help="node model pricing the compute (deltacast --node): i860 (the Delta's node, "
                         "calibrated: results/node_calibration.md) or host (this machine's CPU time)")
    ap.add_argument("--wire", default=DEFAULT_WIRE, choices=["float32", "half", "unorm8"],
                    help="pixel format of the redistribution and gather (the calibration's: unorm8)")
    ap.add_argument("--no-simulated", action="store_true", help="skip the simulated Delta (SMPI)")
    ap.add_argument("--no-host", action="store_true", help="skip the mpirun runs on this machine")
    args = ap.parse_args()
    args.out = dr.results_folder(args.out, args.quick)
    if args.no_simulated and args.no_host:
        ap.error("--no-simulated and --no-host leave nothing to run")

    data = [int(d) for d in (args.data or ("64,128" if args.quick else "64,128,192,256")).split(",")]
    systems = [int(s) for s in (args.systems or ("2,3" if args.quick else "2,3,4,5,6")).split(",")]
    flags = supported_flags(args.deltacast)
    accel = []
    if "--octree" in flags:
        accel += ["--octree", "on"]
    if "--adaptive" in flags:
        accel += ["--adaptive", "on"]
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for d in data:
        for s in systems:
            n = s ** 3
            options = ["--volume", f"gaussian:{d}", "--image", "256x256", "--mode", "iso",
                       "--frames", str(args.frames + 1), "--orbit", "5", "--no-output",
                       "--wire", args.wire, "--node", args.node] + accel
            row = {"data": d, "system": s, "ranks": n}
            row.update({k: "" for k in ("emulated_fps", "wall_fps", "render_cpu_max_ms", "network_ms",
                                        "network_source", "render_charged_max_ms")})
            if not args.no_host:
                row.update(host_cell(args, n, options))
            row.update({"paper_fps": PAPER_FPS.get((d, s), ""), "block_32": d == 32 * s,
                        "fitted": (d, s) in FITTED, "node_model": args.node, "wire": args.wire})
            if not args.no_simulated:
                row.update(simulated_cell(args, n, options))
            rows.append(row)
            print(f"{d}^3 on {n} ranks: simulated {row.get('simulated_fps', 0) or 0:.2f} fps, "
                  f"routed {row['emulated_fps'] or 0:.2f} fps, wall {row['wall_fps'] or 0:.2f} fps",
                  file=sys.stderr)

    stem = args.out / ("fig16_fps" + ("" if args.wire == DEFAULT_WIRE else f"_{args.wire}"))
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    cores = os.cpu_count() or 1
    by = {(r["data"], r["system"]): r for r in rows}
    main_key = "emulated_fps" if args.no_simulated else "simulated_fps"
    cols = ["data \\ system"] + [f"{s}^3" for s in systems]
    table = []
    for d in data:
        cells = []
        for s in systems:
            r = by[(d, s)]
            parts = []
            if not args.no_simulated:
                parts.append(f"{r['simulated_fps']:.2f}")
            if not args.no_host:
                parts.append(f"{r['emulated_fps']:.2f} / {r['wall_fps']:.1f}")
            cell = " · ".join(parts)
            if r["paper_fps"] != "":
                cell += f" (Delta {r['paper_fps']}, {error(r[main_key], r['paper_fps'])})"
            if r["fitted"]:
                cell += " fit"
            if r["block_32"]:
                cell = f"**{cell}**"
            cells.append(cell)
        table.append([f"{d}^3"] + cells)
    what = []
    if not args.no_simulated:
        what.append("simulated Delta fps")
    if not args.no_host:
        what.append("routed fps / wall fps here")
    header = [
        f"machine: {dr.machine_line()}"
        + (f"; up to {max(systems) ** 3} ranks share {cores} cores" if max(systems) ** 3 > cores else ""),
        f"options: --volume gaussian:D --image 256x256 --mode iso --frames {args.frames + 1} --orbit 5 "
        f"--no-output --wire {args.wire} --node {args.node} {' '.join(accel)} (first frame dropped)",
        "cells: " + " · ".join(what) + " (the paper's Delta figure, the main figure's error against it); "
        "bold: 32^3 voxels per node, as the paper underlines; fit: a cell the node model was fitted on",
    ]
    if not args.no_simulated:
        header.append("simulated: scripts/delta.sh -np S^3 (SimGrid SMPI, the Delta's mesh, node channels "
                      "and software costs; compute injected from the node model): 1 / (the slowest "
                      "node's simulated render + redistribution + composite + gather)")
    if not args.no_host:
        header.append(f"routed: mpirun -np S^3 here, 1 / (max render + routed network + max composite), "
                      f"compute priced by --node {args.node}; wall: the real frame rate here")
    notes = []
    if not args.no_simulated:
        def grid(title, cell):
            """A data x system table under `title`, each cell cell(row of that cell)."""
            lines = ["", title, "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
            return lines + ["| " + " | ".join([f"{d}^3"] + [cell(by[(d, s)]) for s in systems]) + " |"
                            for d in data]

        notes += grid("Simulated frame split, ms: render / redistribution / composite / gather "
                      "(each the slowest node's, simulated time)",
                      lambda r: "{:.1f} / {:.1f} / {:.1f} / {:.1f}".format(
                          r["simulated_render_ms"], r["simulated_redistribution_ms"],
                          r["simulated_composite_ms"], r["simulated_gather_ms"]))
        notes += grid("Simulated against routed, the same frames, ms: redistribution simulated / routed · "
                      "gather simulated / routed",
                      lambda r: "{:.2f} / {:.2f} · {:.1f} / {:.1f}".format(
                          r["simulated_redistribution_ms"], r["routed_redistribution_ms"],
                          r["simulated_gather_ms"], r["routed_gather_ms"]))
        notes += grid(f"Real time of each simulation here, s ({args.frames + 1} frames):",
                      lambda r: f"{r['simulated_real_s']:.1f}")
        total = sum(r["simulated_real_s"] for r in rows)
        biggest = max(systems) ** 3
        per_frame = [r["simulated_real_s"] / r["simulated_frames"] for r in rows if r["ranks"] == biggest]
        notes += ["", f"- the simulated sweep took {total / 60:.1f} min here; at {biggest} nodes "
                  f"{min(per_frame):.1f}-{max(per_frame):.1f} s per simulated frame"]
        paper_rows = [r for r in rows if r["paper_fps"] != ""]
        within = [r for r in paper_rows if abs(r["simulated_fps"] / r["paper_fps"] - 1.0) <= WITHIN]
        notes += [f"- within 30 % of the paper: {len(within)} of {len(paper_rows)} cells "
                  f"(goal: at least 9 of 12, node model fitted on {len(FITTED)} cells with 2 constants)"]
        if within:
            nearest = max(within, key=lambda r: abs(r["simulated_fps"] / r["paper_fps"] - 1.0))
            notes += [f"- nearest the bound among those within: {nearest['data']}^3 on {nearest['ranks']} "
                      f"({100.0 * (nearest['simulated_fps'] / nearest['paper_fps'] - 1.0):+.1f} %)"]
        outside = [r for r in paper_rows if r not in within]
        if outside:
            notes += ["- outside: " + "; ".join(
                f"{r['data']}^3 on {r['ranks']} ({error(r['simulated_fps'], r['paper_fps'])})" for r in outside)]
        diag = [by[c] for c in FITTED if c in by]
        if len(diag) > 1:
            rise = diag[-1]["simulated_fps"] / diag[0]["simulated_fps"]
            paper_rise = PAPER_FPS[FITTED[-1]] / PAPER_FPS[FITTED[0]]
            notes += [f"- 32^3 per node from {diag[0]['ranks']} to {diag[-1]['ranks']} nodes: "
                      f"{rise:.2f}x (the paper {paper_rise:.2f}x; goal at least 2x)"]
        for r in rows:
            if r["ranks"] == biggest and r["data"] == 256:
                frame_ms = 1e3 / r["simulated_fps"]
                notes += [f"- {biggest} nodes, 256^3: redistribution {r['simulated_redistribution_ms']:.2f} ms "
                          f"of a {frame_ms:.1f} ms frame ({100 * r['simulated_redistribution_ms'] / frame_ms:.1f} %; "
                          f"goal under 10 %)"]
    elif not args.no_host:
        split = [[f"{d}^3"] + [f"{by[(d, s)]['render_charged_max_ms']:.1f} / {by[(d, s)]['network_ms']:.1f}"
                               for s in systems] for d in data]
        notes += ["", f"Routed frame time split, ms: max render ({args.node}) / network (redistribution + gather)",
                  "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        notes += ["| " + " | ".join(row) + " |" for row in split]
    dr.write_markdown(Path(f"{stem}.md"), "Fig. 16: rendering performance (frames per second)", header, cols,
                      table, notes)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for d in data:
        sub = [by[(d, s)] for s in systems]
        line, = ax.plot([r["ranks"] for r in sub], [r[main_key] for r in sub], "o-",
                        label=f"{d}³ " + ("routed" if args.no_simulated else "simulated Delta"))
        paper = [(r["ranks"], r["paper_fps"]) for r in sub if r["paper_fps"] != ""]
        if paper:
            ax.plot(*zip(*paper), "s--", color=line.get_color(), alpha=0.6, label=f"{d}³ Delta (paper)")
    ax.set(xscale="log", yscale="log", xlabel="nodes", ylabel="frames per second", title="Fig. 16: 256² isosurface")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f"{stem}.png", dpi=110)
    print(f"wrote {stem}.csv, {stem}.md, {stem}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
