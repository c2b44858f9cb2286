#!/usr/bin/env python3
"""Image partition against object partition on the simulated Delta: bytes moved and fps.

The paper's argument (Secs. 4.2-4.3) is a comparison: image-partition algorithms move volume
data every frame (eqs. 5-7, Figs. 7-9), object-partition algorithms move pixels (eqs. 8-13).
Each cell here is deltacast rendering an orbit (a few degrees per frame, the case where a cache
helps) of a 256^2 isosurface view on the simulated Delta (scripts/delta.sh: SimGrid's SMPI, N
nodes on the contended mesh, compute priced by the i860 node model), once with
`--algorithm object` and with `--algorithm image` at caches from 0 to the whole volume per node.

For image partition the measured bricks moved per frame are set beside eq. 5, m = d - r d / n,
with r = min(n, 1 + n C / d) for a cache of C bytes per node (d = every voxel as float32). The
first frame fills the caches; the steady columns average the frames after it.

Usage: scripts/image_vs_object.py [--quick] [--data 64,128,256] [--systems 2,3,4,6]
                                  [--frames 4] [--orbit 3] [--delta scripts/delta.sh] [--out results]
"""

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

# Cache sizes per node as fractions of the volume's bytes (0 = none, 1 = the whole volume).
CACHE_FRACTIONS = [0.0, 0.25, 0.5, 1.0]
# Random tiles make every node need nearly every brick; at large n that is n copies of the
# volume in one SMPI process, so they run only up to this node count.
RANDOM_TILES_MAX_NODES = 27


def steady(frames):
    """The frames after the first (which fills the caches), or the only one."""
    return frames[1:] if len(frames) > 1 else frames


def cell(report, size, nodes, algorithm, assign, fraction, real_s):
    frames = report["frames"]
    rest = steady(frames)
    first = frames[0]
    d = 4.0 * size ** 3
    row = {
        "size": size,
        "nodes": nodes,
        "algorithm": algorithm,
        "assign": assign,
        "cache_fraction": fraction,
        "cache_bytes": report.get("cache_bytes", 0) if algorithm == "image" else 0,
        "volume_bytes": int(d),
        "first_bytes": first["bytes_sent"],
        "steady_bytes": dr.mean(f["bytes_sent"] for f in rest),
        "steady_messages": dr.mean(f["messages_sent"] for f in rest),
        "steady_busiest_link_bytes": dr.mean(f["delta_redistribution"]["busiest_link_bytes"] for f in rest),
        "steady_simulated_redistribution_ms": 1e3 * dr.mean(
            f["phases"]["redistribute"]["wall_s"]["max"] for f in rest),
        "steady_routed_redistribution_ms": 1e3 * dr.mean(f["delta_redistribution"]["routed_s"] for f in rest),
        "steady_render_ms": 1e3 * dr.mean(f["phases"]["render"]["wall_s"]["max"] for f in rest),
        "steady_gather_ms": 1e3 * dr.mean(f["phases"]["gather"]["wall_s"]["max"] for f in rest),
        "steady_simulated_fps": dr.mean(f["emulated_fps"] for f in rest),
        "first_simulated_fps": first["emulated_fps"],
        "replication": "",
        "eq5_bytes": "",
        "steady_over_eq5": "",
        "eq6_ms": "",
        "eq7_ms": "",
        "bricks_fetched": "",
        "bricks_needed": "",
        "simulation_real_s": round(real_s, 1),
    }
    if algorithm == "image":
        ip = [f["image_partition"] for f in rest]
        row["replication"] = ip[0]["replication"]
        row["eq5_bytes"] = ip[0]["eq5_bytes"]
        row["steady_over_eq5"] = row["steady_bytes"] / ip[0]["eq5_bytes"] if ip[0]["eq5_bytes"] > 0 else ""
        row["eq6_ms"] = 1e3 * ip[0]["eq6_s"]
        row["eq7_ms"] = 1e3 * ip[0]["eq7_s"]
        row["bricks_fetched"] = dr.mean(x["bricks_fetched"] for x in ip)
        row["bricks_needed"] = dr.mean(x["bricks_needed"] for x in ip)
    return row


def fmt_mb(b):
    return f"{b / 1e6:.3f}" if b != "" else ""


def fmt(v, spec):
    return format(v, spec) if v != "" else ""


def label(r):
    if r["algorithm"] == "object":
        return "object"
    return f"image {r['assign']} cache {r['cache_fraction']:g}d"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="64^3 and 128^3 on 2^3 and 3^3 nodes only")
    ap.add_argument("--data", default=None, help="comma-separated cube edges, e.g. 64,128,256")
    ap.add_argument("--systems", default=None, help="comma-separated system edges (n = e^3), e.g. 2,3,4,6")
    ap.add_argument("--frames", type=int, default=4, help="steady frames per cell (one more is run first)")
    ap.add_argument("--orbit", type=float, default=3.0, help="degrees per frame")
    ap.add_argument("--delta", type=Path, default=dr.default_delta())
    ap.add_argument("--out", type=Path, default=None,
                    help="folder for the table, CSV and plot (results/; results/quick/ with --quick)")
    args = ap.parse_args()
    args.out = dr.results_folder(args.out, args.quick)
    args.out.mkdir(parents=True, exist_ok=True)
    data = [int(d) for d in (args.data or ("64,128" if args.quick else "64,128,256")).split(",")]
    systems = [int(s) for s in (args.systems or ("2,3" if args.quick else "2,3,4,6")).split(",")]

    common = ["--image", "256x256", "--frames", str(args.frames + 1), "--orbit", str(args.orbit),
              "--node", "i860", "--no-output"]
    rows = []
    for size in data:
        for edge in systems:
            n = edge ** 3
            base = common + ["--volume", f"gaussian:{size}"]
            report, real_s = dr.run_simulated(args.delta, n, base)
            rows.append(cell(report, size, n, "object", "random", 0.0, real_s))
            runs = [("contiguous", f) for f in CACHE_FRACTIONS]
            if n <= RANDOM_TILES_MAX_NODES:
                runs.append(("random", 0.0))
            for assign, fraction in runs:
                cache = int(fraction * 4 * size ** 3)
                report, real_s = dr.run_simulated(
                    args.delta, n, base + ["--algorithm", "image", "--assign", assign, "--cache", str(cache)])
                rows.append(cell(report, size, n, "image", assign, fraction, real_s))

    stem = args.out / "image_vs_object"
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    cols = ["data", "nodes", "algorithm", "r", "MB/frame first", "MB/frame steady", "eq. 5 MB",
            "steady / eq. 5", "busiest link KB", "redist. ms (sim.)", "eq. 6 / 7 ms", "render ms",
            "gather ms", "fps (sim.)"]
    table = []
    for r in rows:
        table.append([
            f"{r['size']}^3", r["nodes"], label(r), fmt(r["replication"], ".2f"), fmt_mb(r["first_bytes"]),
            fmt_mb(r["steady_bytes"]), fmt_mb(r["eq5_bytes"]), fmt(r["steady_over_eq5"], ".1f"),
            f"{r['steady_busiest_link_bytes'] / 1e3:.1f}", f"{r['steady_simulated_redistribution_ms']:.1f}",
            (f"{r['eq6_ms']:.1f} / {r['eq7_ms']:.1f}" if r["eq6_ms"] != "" else ""),
            f"{r['steady_render_ms']:.1f}", f"{r['steady_gather_ms']:.1f}", f"{r['steady_simulated_fps']:.2f}"])

    # Which algorithm wins each (size, nodes) cell, by steady simulated fps.
    notes = ["## Who wins", ""]
    wins = {"object": 0, "image": 0}
    for size in data:
        for edge in systems:
            n = edge ** 3
            group = [r for r in rows if r["size"] == size and r["nodes"] == n]
            obj = next(r for r in group if r["algorithm"] == "object")
            img = [r for r in group if r["algorithm"] == "image"]
            best = max(img, key=lambda r: r["steady_simulated_fps"])
            none = next(r for r in img if r["assign"] == "contiguous" and r["cache_fraction"] == 0.0)
            winner = "image" if best["steady_simulated_fps"] > obj["steady_simulated_fps"] else "object"
            wins[winner] += 1
            notes.append(
                f"- {size}^3 on {n} nodes: object {obj['steady_simulated_fps']:.2f} fps moving "
                f"{obj['steady_bytes'] / 1e6:.2f} MB/frame; image without a cache "
                f"{none['steady_simulated_fps']:.2f} fps moving {none['steady_bytes'] / 1e6:.2f} MB/frame; "
                f"best image ({label(best)}) {best['steady_simulated_fps']:.2f} fps moving "
                f"{best['steady_bytes'] / 1e6:.2f} MB/frame: **{winner}** wins.")
    notes += ["", f"Object partition wins {wins['object']} of {wins['object'] + wins['image']} cells, "
              f"image partition (with its best cache) {wins['image']}."]
    ratios = [r["steady_over_eq5"] for r in rows if r["steady_over_eq5"] != ""]
    if ratios:
        notes += ["", f"Measured bricks against eq. 5 (where eq. 5 is not 0): {min(ratios):.1f}x to "
                  f"{max(ratios):.1f}x. Eq. 5 counts the volume moved once (d - r d / n); here every node "
                  f"fetches each brick its tiles' rays enter, so a brick that several nodes' tiles "
                  f"see moves several times, and bricks carry their ghost voxels. Below 1, a cache "
                  f"keeps just the bricks its node's tiles see, where eq. 5's r replicates d "
                  f"evenly; a whole-volume cache (r = n, eq. 5 = 0) still fetches the bricks an "
                  f"orbit brings into a node's tiles for the first time."]
    # The render phase: the same samples in total (the same global sample positions), but the
    # slowest node's share differs with the partition.
    slower = []
    for size in data:
        for edge in systems:
            n = edge ** 3
            group = [r for r in rows if r["size"] == size and r["nodes"] == n]
            obj = next(r for r in group if r["algorithm"] == "object")
            img = next(r for r in group if r["algorithm"] == "image" and r["assign"] == "contiguous"
                       and r["cache_fraction"] == 1.0)
            slower.append(img["steady_render_ms"] / obj["steady_render_ms"])
    notes += ["", f"Render phase (slowest node), image with contiguous tiles over object: {min(slower):.2f}x to "
              f"{max(slower):.2f}x. Both render the same samples in total; contiguous tiles over a volume whose "
              f"content sits near the centre give the nodes with central tiles more of them than blocks do."]
    header = [
        "simulated Delta (scripts/delta.sh, SimGrid SMPI), compute priced by the i860 node model",
        f"256x256 isosurface of the built-in Gaussian volume, orbit {args.orbit:g} degrees per frame, "
        f"{args.frames + 1} frames per cell; 'first' is frame 0 (cold caches), 'steady' the mean of the rest",
        "object: direct compositing, random 16 px (auto) regions; image: tiles = the same regions, "
        "contiguous (or random) assignment, bricks = blocks with ghosts, cache C per node as a fraction of d",
        "r = min(n, 1 + n C / d); eq. 5 m = d - r d / n; eqs. 6-7: m / (1.2 n^(1/2) c), m / (1.2 n^(2/3) c)",
        f"machine: {dr.machine_line()}",
    ]
    dr.write_markdown(Path(f"{stem}.md"), "Image partition against object partition", header, cols, table, notes)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for size, marker in zip(data, "osD^v"):
        for name, pick, style in [
            ("object", lambda r: r["algorithm"] == "object", "-"),
            ("image, no cache", lambda r: r["algorithm"] == "image" and r["assign"] == "contiguous"
             and r["cache_fraction"] == 0.0, "--"),
            ("image, whole cache", lambda r: r["algorithm"] == "image" and r["assign"] == "contiguous"
             and r["cache_fraction"] == 1.0, ":"),
        ]:
            sel = [r for r in rows if r["size"] == size and pick(r)]
            xs = [r["nodes"] for r in sel]
            # A whole cache on few nodes moves nothing in the steady frames: no point on a log axis.
            moved = [(r["nodes"], r["steady_bytes"] / 1e6) for r in sel if r["steady_bytes"] > 0]
            axes[0].plot([x for x, _ in moved], [y for _, y in moved], style, marker=marker,
                         label=f"{size}^3 {name}")
            axes[1].plot(xs, [r["steady_simulated_fps"] for r in sel], style, marker=marker,
                         label=f"{size}^3 {name}")
        eq = [r for r in rows if r["size"] == size and r["algorithm"] == "image" and r["assign"] == "contiguous"
              and r["cache_fraction"] == 0.0]
        axes[0].plot([r["nodes"] for r in eq], [r["eq5_bytes"] / 1e6 for r in eq], "k-", alpha=0.25,
                     marker=marker, label=f"{size}^3 eq. 5 (r = 1)")
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("nodes")
    axes[0].set_ylabel("MB moved per frame (steady)")
    axes[0].set_title("data movement (points at 0 left out)")
    axes[1].set_xscale("log")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("nodes")
    axes[1].set_ylabel("frames per second (simulated Delta)")
    axes[1].set_title("emulated Delta fps")
    axes[0].legend(fontsize=6, ncol=2)
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(f"{stem}.png", dpi=110)
    print(f"wrote {stem}.md, {stem}.csv and {stem}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
