#!/usr/bin/env python3
"""Calibrates the i860 node model (--node i860) against the paper's Fig. 16.

Every cell of Fig. 16 the paper gives is run once (256^2, iso, the paper's accelerations as in
scripts/fig16_fps.py, --node i860 so the reports carry every rank's counts). A frame's time on the
Delta is modelled as the program's emulated frame time with the i860 preset,

    max over ranks (F + k * R_r) + network + max over ranks (k * C_r)

where R_r is rank r's render work in i860 cycles at 40 MHz (rays cast, samples, shadings,
interpolated pixels and pixels packed for the redistribution, each times its cycle estimate in
src/mesh_map/node_model.cpp), C_r its composite work (pixels unpacked, over() calls, pixels packed
for the gather), and network the routed prediction of the redistribution and the gather (the
report's delta_redistribution and delta_gather routed_s). Two constants are fitted: k, one scale over
every cycle estimate (their ratios stay as reasoned from the processor), and F, a fixed time per frame
and node for what the counts do not see; on the three cells of the underlined 32^3-per-node diagonal
(64^3 on 8, 128^3 on 64, 192^3 on 216 nodes), by least squares on log fps. Every other cell is
predicted.

Writes results/node_calibration.md and .csv (constants, fitted and predicted cells against the
paper) and prints the two constants to put in node_model.cpp (kCycleScale, kFrameS).

Usage: scripts/calibrate_node.py [--deltacast PATH] [--out results] [--runs DIR] [--reuse]
"""

import argparse
import csv
import json
import math
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402
from fig16_fps import FITTED, PAPER_FPS  # noqa: E402


# The counts and the i860 costs that price them; cycles per operation are read back from the
# report's costs (cycles = seconds * 40e6 / the preset's scale), so they cannot drift apart.
RENDER_KEYS = {"rays_cast": "ray_s", "samples": "sample_s", "shadings": "shading_s",
               "interpolated_px": "interpolated_s", "packed_px": "pack_s"}
COMPOSITE_KEYS = {"unpacked_px": "unpack_s", "over_px": "over_s", "gather_packed_px": "pack_s"}


def preset_scale() -> float:
    """The cycle scale the i860 preset was built with (the reports' costs include it)."""
    text = (dr.ROOT / "src" / "mesh_map" / "node_model.cpp").read_text()
    found = re.search(r"constexpr double kCycleScale = ([0-9.eE+-]+);", text)
    if not found:
        raise RuntimeError("kCycleScale not found in src/mesh_map/node_model.cpp")
    return float(found.group(1))


def run_cell(args, d, s) -> dict:
    path = args.runs / f"cell_{d}_{s}.json"
    if args.reuse and path.exists():
        return json.loads(path.read_text())
    report = dr.run_deltacast(args.deltacast, s ** 3, [
        "--volume", f"gaussian:{d}", "--image", "256x256", "--mode", "iso",
        "--frames", str(args.frames + 1), "--orbit", "5", "--no-output", "--wire", args.wire,
        "--octree", "on", "--adaptive", "on", "--node", "i860", "--network-time", "routed"])
    # The cycle scale the binary's preset was built with, to read the cycles back (cell_work).
    report["cycle_scale"] = preset_scale()
    args.runs.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report))
    return report


def cell_work(report: dict) -> list:
    """Per frame: (per-rank render cycles, per-rank composite cycles, network s).

    The report's i860 costs are cycles * 25 ns * the preset's scale (saved beside the report by
    run_cell); dividing by that gives the cycles back."""
    costs = report["node_costs"]
    per_cycle = report["cycle_scale"] / 40e6
    frames = []
    for f in report["frames"][1:]:  # as fig16_fps.py: the first frame is dropped
        by = f["counts_by_rank"]
        n = len(by["samples"])
        render = [sum(by[k][r] * costs[c] for k, c in RENDER_KEYS.items()) / per_cycle for r in range(n)]
        compose = [sum(by[k][r] * costs[c] for k, c in COMPOSITE_KEYS.items()) / per_cycle
                   for r in range(n)]
        network = f["delta_redistribution"]["routed_s"] + f["delta_gather"]["routed_s"]
        frames.append((max(render), max(compose), network, max(render) / (sum(render) / n)))
    return frames


def predict(work: list, k: float, frame_s: float) -> dict:
    cycle_s = 1.0 / 40e6
    total = render_s = network_s = composite_s = 0.0
    for render, compose, network, _ in work:
        r = frame_s + k * render * cycle_s
        c = k * compose * cycle_s
        render_s += r
        composite_s += c
        network_s += network
        total += r + network + c
    n = len(work)
    return {"fps": n / total, "render_ms": 1e3 * render_s / n, "network_ms": 1e3 * network_s / n,
            "composite_ms": 1e3 * composite_s / n}


def fit(works: dict) -> tuple:
    """Least squares on log(fps / paper fps) over the fitted cells, over k > 0 and F >= 0: a grid
    (k on a log scale, F in ms), then finer grids around the best point."""
    def loss(k, f):
        return sum(math.log(predict(works[c], k, f)["fps"] / PAPER_FPS[c]) ** 2 for c in FITTED)

    best = min((loss(10 ** (lk / 20), f / 1e3), 10 ** (lk / 20), f / 1e3)
               for lk in range(-40, 41) for f in range(0, 501, 5))
    dk, df = 10 ** (1 / 20), 5e-3
    for _ in range(8):
        _, k0, f0 = best
        best = min([best] + [(loss(k0 * dk ** (i / 4), max(0.0, f0 + df * j / 4)), k0 * dk ** (i / 4),
                              max(0.0, f0 + df * j / 4)) for i in range(-4, 5) for j in range(-4, 5)])
        dk, df = dk ** 0.25, df / 4
    return best[1], best[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--deltacast", type=Path, default=dr.default_binary())
    ap.add_argument("--out", type=Path, default=dr.ROOT / "results")
    ap.add_argument("--runs", type=Path, default=dr.ROOT / "build" / "node_calibration",
                    help="folder for the cells' reports")
    ap.add_argument("--reuse", action="store_true", help="read the cells' reports from --runs if there")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--wire", default="unorm8", choices=["float32", "half", "unorm8"],
                    help="pixel format of the redistribution and gather (the Delta renderer sent "
                         "8-bit pixels, not 16-byte floats)")
    ap.add_argument("--note", action="append", default=[], help="a paragraph to add under the table")
    args = ap.parse_args()

    cells = sorted(PAPER_FPS)
    works = {}
    for d, s in cells:
        works[(d, s)] = cell_work(run_cell(args, d, s))
        print(f"{d}^3 on {s ** 3}: {len(works[(d, s)])} frames", file=sys.stderr)
    k, f_s = fit(works)

    rows = []
    for d, s in cells:
        p = predict(works[(d, s)], k, f_s)
        paper = PAPER_FPS[(d, s)]
        rows.append({"data": d, "system": s, "ranks": s ** 3, "role": "fitted" if (d, s) in FITTED else "predicted",
                     "paper_fps": paper, "model_fps": round(p["fps"], 3),
                     "error_pct": round(100 * (p["fps"] / paper - 1), 1),
                     "render_ms": round(p["render_ms"], 2), "network_ms": round(p["network_ms"], 2),
                     "composite_ms": round(p["composite_ms"], 2),
                     "render_imbalance": round(sum(w[3] for w in works[(d, s)]) / len(works[(d, s)]), 2)})
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "node_calibration.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    within = [r for r in rows if abs(r["error_pct"]) <= 30]
    diag = [next(r for r in rows if (r["data"], r["system"]) == c) for c in FITTED]
    rise = diag[-1]["model_fps"] / diag[0]["model_fps"]
    header = [
        f"machine: {dr.machine_line()} (the figures do not depend on it: every count is the renderer's own)",
        f"cells: mpirun -np S^3 deltacast --volume gaussian:D --image 256x256 --mode iso --frames "
        f"{args.frames + 1} --orbit 5 --no-output --wire {args.wire} --octree on --adaptive on --node i860 "
        "--network-time routed (first frame dropped)",
        "model: frame = max_r(F + k R_r) + routed network + max_r(k C_r), R and C in i860 cycles at 40 MHz; "
        "R: rays cast, samples, shadings, interpolated pixels, pixels packed for the redistribution; C: pixels "
        "unpacked, over() calls, pixels packed for the gather (cycle estimates per operation: "
        "src/mesh_map/node_model.cpp)",
        f"fitted on {', '.join(f'{d}^3 on {s ** 3}' for d, s in FITTED)} (the paper's underlined 32^3-per-node "
        "diagonal), by least squares on log fps; every other cell predicted",
        f"constants: cycle scale k = {k:.4g}, frame time F = {1e3 * f_s:.2f} ms (kCycleScale, kFrameS in "
        "src/mesh_map/node_model.cpp)",
        f"goal: >= 9 of 12 cells within 30 %: {len(within)} of {len(rows)}; 32^3 diagonal rising >= 2x from 8 to "
        f"216 nodes: {rise:.2f}x (paper {PAPER_FPS[FITTED[-1]] / PAPER_FPS[FITTED[0]]:.2f}x)",
    ]
    cols = ["data", "nodes", "role", "paper fps", "model fps", "error %", "render ms", "network ms",
            "composite ms", "render max/mean"]
    table = [[f"{r['data']}^3", r["ranks"], r["role"], r["paper_fps"], f"{r['model_fps']:.2f}",
              f"{r['error_pct']:+.1f}", f"{r['render_ms']:.1f}", f"{r['network_ms']:.1f}",
              f"{r['composite_ms']:.1f}", f"{r['render_imbalance']:.2f}"] for r in rows]
    missed = [r for r in rows if abs(r["error_pct"]) > 30]
    notes = ["render ms: F + the slowest rank's render charge; render max/mean: the slowest rank's render "
             "work over the mean rank's (1 = balanced)."]
    if missed:
        notes.append("Outside 30 %: " + "; ".join(
            f"{r['data']}^3 on {r['ranks']} ({r['error_pct']:+.1f} %, {abs(r['error_pct']) - 30:.1f} points "
            f"past the bound)" for r in missed) + ".")
    dr.write_markdown(args.out / "node_calibration.md", "i860 node model: calibration against Fig. 16",
                      header, cols, table, notes + list(args.note))
    print(f"kCycleScale = {k:.4g}, kFrameS = {f_s:.4g}; {len(within)} of {len(rows)} cells within 30 %, "
          f"diagonal {rise:.2f}x")
    print(f"wrote {args.out / 'node_calibration.md'}, {args.out / 'node_calibration.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
