#!/usr/bin/env python3
"""Compositing strategies side by side: direct send, binary swap and radix-k, dense and sparse.

For each node count and image size, deltacast renders the default scene (gaussian:128, iso) and
composites it with each scheme (--composite direct | binary-swap | radix-k, IceT's factors), with
every pixel of each rectangle on the wire (--sparse off) and with active pixels only (--sparse on).
Every cell runs on the simulated Delta (scripts/delta.sh: SimGrid SMPI, N simulated nodes on the
contended mesh, compute priced by the i860 node model), whose report gives the counts (bytes,
messages, the busiest link of the virtual mesh), the routed model's time for them (the same
mesh_map routing mpirun runs report) and the simulated time of every phase. Large node counts
run fast there: SMPI starts 216 ranks in one process, where mpirun needs about 40 s here.

Under mpirun on this machine the same cells run at 2 ranks (no more ranks than cores) and at 4
and 8 ranks (oversubscribed, labelled so), for the wall time of the compositing phases.

Usage: scripts/compositing_strategies.py [--quick] [--no-host] [--no-simulated]
                                         [--deltacast PATH] [--delta scripts/delta.sh] [--out results]
"""

import argparse
import csv
import os
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

SCHEMES = ["direct", "binary-swap", "radix-k"]
LAYOUTS = ["off", "on"]  # --sparse


def cell_options(args, size: int, scheme: str, sparse: str, frames: int) -> list:
    return ["--image", f"{size}x{size}", "--frames", str(frames), "--orbit", "20",
            "--no-output", "--node", "i860", "--composite", scheme, "--sparse", sparse]


def ms(frames, get) -> float:
    return 1e3 * dr.mean(get(f) for f in frames)


def phase_max(name):
    return lambda f: f["phases"][name]["wall_s"]["max"]


def figures(report: dict, frames: list) -> dict:
    """The counts and the routed model's times of a report's `frames` (the program's own, the
    same under SMPI and mpirun), means over them."""
    red = lambda key: lambda f: f["delta_redistribution"][key]  # noqa: E731
    return {
        "composite": report["composite"],
        "mesh": report["mesh"],
        "rounds": dr.mean(max(1, len(f.get("composite_rounds", []))) for f in frames),
        "bytes": dr.mean(f["bytes_sent"] for f in frames),
        "messages": dr.mean(f["messages_sent"] for f in frames),
        "pixels_sent": dr.mean(f["pixels_sent"] for f in frames),
        "active_px_sent": dr.mean(f["active_px_sent"] for f in frames),
        "busiest_link_bytes": dr.mean(red("busiest_link_bytes")(f) for f in frames),
        "routed_ms": ms(frames, red("routed_s")),
        "gather_bytes": dr.mean(f["gather_bytes"] for f in frames),
        "routed_gather_ms": ms(frames, lambda f: f["delta_gather"]["routed_s"]),
        # The slowest node's merge (over(), unpacking, packing for the gather) on the i860 model.
        "composite_i860_ms": ms(frames, lambda f: f["phases"]["composite"]["charged_s"]["max"]),
    }


def total_ms(r) -> float:
    """Compositing on the Delta as the routed model prices it: the rounds' network, the slowest
    node's merge on the i860 model and the gather's network."""
    return r["routed_ms"] + r["composite_i860_ms"] + r["routed_gather_ms"]


def simulated_cell(args, n: int, size: int, scheme: str, sparse: str) -> dict:
    report, real_s = dr.run_simulated(args.delta, n,
                                      cell_options(args, size, scheme, sparse, args.frames))
    cell = figures(report, report["frames"])
    cell.update(phase_ms(report["frames"], "simulated"))
    cell["simulated_real_s"] = real_s
    return cell


def host_cell(args, n: int, size: int, scheme: str, sparse: str) -> dict:
    # One more frame than the simulated run, the first dropped: it warms caches and connections.
    report = dr.run_deltacast(args.deltacast, n,
                              cell_options(args, size, scheme, sparse, args.host_frames + 1))
    frames = report["frames"][1:]
    cell = figures(report, frames)
    # The median: a frame descheduled by another job on this machine's cores does not move it.
    cell.update(phase_ms(frames, "wall", statistics.median))
    return cell


def phase_ms(frames: list, prefix: str, average=None) -> dict:
    """The slowest rank's time in each compositing phase per frame, averaged over the frames
    (mean unless `average` is given): simulated time under SMPI, this machine's wall time under
    mpirun."""
    average = average or dr.mean
    return {f"{prefix}_{name}_ms": 1e3 * average([phase_max(phase)(f) for f in frames])
            for name, phase in (("redistribution", "redistribute"), ("composite", "composite"),
                                ("gather", "gather"))}


def best(rows, key):
    return min(rows, key=lambda r: r[key])


def verdict(rows, images, nodes) -> list:
    """Which scheme the Delta should have used at each size, and why, from the figures."""
    out = []
    for size in images:
        for sparse in LAYOUTS:
            winners, why = [], []
            for n in nodes:
                sub = [r for r in rows if r["image"] == size and r["nodes"] == n and r["sparse"] == sparse]
                if len(sub) < 2:
                    continue
                ranked = sorted(sub, key=total_ms)
                a, b = ranked[0], ranked[1]
                winners.append(f"{a['composite']} at {n}")
                why.append(f"{n}: {total_ms(a):.1f} against {b['composite']}'s {total_ms(b):.1f} ms "
                           f"(rounds {a['routed_ms']:.1f} / {b['routed_ms']:.1f}, merge "
                           f"{a['composite_i860_ms']:.1f} / {b['composite_i860_ms']:.1f}, "
                           f"{a['messages']:.0f} / {b['messages']:.0f} messages)")
            if winners:
                names = {w.split(" at ")[0] for w in winners}
                which = (f"{names.pop()} at every node count" if len(names) == 1
                         else ", ".join(winners))
                out.append(f"- {size}^2, sparse {sparse}: cheapest by the routed total: {which}. "
                           f"Against the next best, ms: {'; '.join(why)}.")
    swap_more = all(r["bytes"] > d["bytes"] for r in rows for d in rows
                    if r["scheme"] != "direct" and d["scheme"] == "direct" and r["sparse"] == "off"
                    and (r["image"], r["nodes"], r["sparse"]) == (d["image"], d["nodes"], d["sparse"]))
    merge_more = all(r["composite_i860_ms"] >= d["composite_i860_ms"] for r in rows for d in rows
                     if r["scheme"] != "direct" and d["scheme"] == "direct"
                     and (r["image"], r["nodes"], r["sparse"]) == (d["image"], d["nodes"], d["sparse"]))
    out.append(f"- dense, the swap schemes send more bytes than direct send in every cell: "
               f"{'yes' if swap_more else 'no'}; dense and sparse, their slowest node merges at "
               f"least as long on the i860 as direct send's in every cell: "
               f"{'yes' if merge_more else 'no'}")
    direct_everywhere = all(min((r for r in rows if (r["image"], r["nodes"], r["sparse"]) == key),
                                key=total_ms)["scheme"] == "direct"
                            for key in {(r["image"], r["nodes"], r["sparse"]) for r in rows})
    if direct_everywhere and merge_more:
        out.append(
            "- So the Delta's direct send of interleaved regions (the paper's) was the right scheme "
            "at every size measured here, dense or sparse: it moves each pixel once to its owner "
            "and composites it there once, where binary swap and radix-k resend what earlier "
            "rounds composited (their bytes grow with the rounds) and composite every pixel of "
            "each piece in every round, which on a 40 MHz i860 costs more than the network saves. "
            "Their advantage, fewer and larger messages, pays where the software cost per "
            "message dominates: with sparse fragments at 256^2 radix-k's rounds alone are "
            "cheaper than direct send's where the best-by-rounds column names it, but its merges "
            "take that back. Sparse fragments (IceT's active-pixel encoding) would have helped "
            "the Delta most: they cut direct send's bytes to the share of pixels that are not "
            "empty and its gather likewise.")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="8 and 27 nodes, 256^2 only, one frame (results/quick/)")
    dr.add_run_arguments(ap)
    ap.add_argument("--frames", type=int, default=None,
                    help="frames per simulated cell (2; 1 with --quick)")
    ap.add_argument("--host-frames", type=int, default=None,
                    help="frames averaged per mpirun cell, after one dropped (8; 3 with --quick)")
    args = ap.parse_args()
    args.out = dr.results_folder(args.out, args.quick)
    if args.no_simulated and args.no_host:
        ap.error("--no-simulated and --no-host leave nothing to run")
    if args.frames is None:
        args.frames = 1 if args.quick else 2
    if args.host_frames is None:
        args.host_frames = 3 if args.quick else 8
    if args.frames < 1 or args.host_frames < 1:
        ap.error("--frames and --host-frames must be at least 1")
    nodes = [8, 27] if args.quick else [8, 27, 64, 125, 216]
    images = [256] if args.quick else [256, 512]
    host_ranks = [2, 4] if args.quick else [2, 4, 8]
    cores = os.cpu_count() or 1
    args.out.mkdir(parents=True, exist_ok=True)

    rows = []
    for size in images:
        for n in nodes:
            for scheme in SCHEMES:
                for sparse in LAYOUTS:
                    row = {"source": "simulated", "image": size, "nodes": n, "scheme": scheme,
                           "sparse": sparse}
                    if args.no_simulated:
                        continue
                    row.update(simulated_cell(args, n, size, scheme, sparse))
                    rows.append(row)
                    print(f"{size}^2, {n} nodes, {row['composite']}, sparse {sparse}: "
                          f"{row['bytes'] / 1e6:.3f} MB, routed {row['routed_ms']:.2f} ms, simulated "
                          f"{row['simulated_redistribution_ms']:.2f} ms", file=sys.stderr)
    host_rows = []
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if not args.no_host:
        for size in images:
            for n in host_ranks:
                for scheme in SCHEMES:
                    for sparse in LAYOUTS:
                        row = {"source": "host", "image": size, "nodes": n, "scheme": scheme,
                               "sparse": sparse, "oversubscribed": n > cores}
                        row.update(host_cell(args, n, size, scheme, sparse))
                        host_rows.append(row)

    stem = args.out / "compositing_strategies"
    all_rows = rows + host_rows
    fields = []
    for r in all_rows:
        fields += [k for k in r if k not in fields]
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(all_rows)

    header = [
        f"machine: {dr.machine_line()}",
        f"options: --image SxS --frames F --orbit 20 --no-output --node i860 "
        "--composite SCHEME --sparse off|on (the default scene: gaussian:128, iso, float32 wire, "
        f"--region auto, p2p exchange; radix-k with IceT's factors); F = {args.frames} on the "
        f"simulated Delta, {args.host_frames + 1} under mpirun (the first dropped)",
        "bytes, messages: what the compositing rounds (direct: the redistribution) sent, summed over "
        "the ranks, mean per frame; 'empty': the share of the pixels sent that were empty on the "
        "wire (1 - active / pixels sent), which sparse leaves out",
        "busiest link, routed ms: the routed Delta model on the virtual near-square mesh "
        "(mesh_map: max(busiest link / c, busiest node channel) + software costs + hops, the "
        "rounds' sums); merge i860 ms: the slowest node's composite phase (over(), unpacking, "
        "packing its part) priced by the i860 node model; gather routed ms: the routed model for "
        "the final gather of the frame to rank 0 (sparse with --sparse on); total: the three added",
        "simulated ms: the slowest node's phases on the simulated Delta (scripts/delta.sh, SimGrid "
        "SMPI; compute injected from the i860 node model, a swap round's merge between the rounds): "
        "rounds (network, with the waits for partners still merging) / merge / gather",
    ]
    cols = ["image", "nodes", "mesh", "scheme", "rounds", "sparse", "MB", "empty", "messages",
            "busiest link KB", "routed ms", "merge i860 ms", "gather routed ms", "total ms",
            "simulated ms: rounds / merge / gather"]
    table = []
    for r in rows:
        table.append([r["image"], r["nodes"], r["mesh"], r["composite"], f"{r['rounds']:.0f}",
                      r["sparse"], f"{r['bytes'] / 1e6:.3f}",
                      f"{100 * (1 - r['active_px_sent'] / r['pixels_sent']):.1f} %" if r["pixels_sent"] else "-",
                      f"{r['messages']:.0f}", f"{r['busiest_link_bytes'] / 1e3:.1f}",
                      f"{r['routed_ms']:.2f}", f"{r['composite_i860_ms']:.2f}",
                      f"{r['routed_gather_ms']:.2f}", f"{total_ms(r):.2f}",
                      f"{r['simulated_redistribution_ms']:.2f} / {r['simulated_composite_ms']:.2f} / "
                      f"{r['simulated_gather_ms']:.2f}"])

    notes = []
    if rows:
        notes.append(f"- the simulations took {sum(r['simulated_real_s'] for r in rows) / 60:.1f} min "
                     f"here ({max(r['simulated_real_s'] for r in rows):.1f} s for the longest cell)")
        notes += ["", "The cheapest scheme per cell: by the routed total (rounds + merge + gather), by "
                  "the rounds' routed network alone, and by the simulated rounds + merge (the sum of "
                  "the two slowest-node figures), dense and sparse:", "",
                  "| image | nodes | dense: total / rounds / simulated | sparse: total / rounds / "
                  "simulated | direct's sparse / dense bytes |", "|---|---|---|---|---|"]
        sim = lambda r: r["simulated_redistribution_ms"] + r["simulated_composite_ms"]  # noqa: E731
        for size in images:
            for n in nodes:
                cell = [r for r in rows if r["image"] == size and r["nodes"] == n]
                if not cell:
                    continue
                out = []
                for sparse in LAYOUTS:
                    sub = [r for r in cell if r["sparse"] == sparse]
                    a = min(sub, key=total_ms)
                    b = best(sub, "routed_ms")
                    c = min(sub, key=sim)
                    out.append(f"{a['composite']} {total_ms(a):.1f} ms / {b['composite']} "
                               f"{b['routed_ms']:.1f} ms / {c['composite']} {sim(c):.1f} ms")
                d = {r["sparse"]: r for r in cell if r["scheme"] == "direct"}
                ratio = d["on"]["bytes"] / d["off"]["bytes"] if d.get("off") and d["off"]["bytes"] else float("nan")
                notes.append(f"| {size} | {n} | {out[0]} | {out[1]} | {ratio:.3f} |")
        notes += [""] + verdict(rows, images, nodes)
    if host_rows:
        notes += ["", f"This machine's wall time (mpirun, slowest rank, median over {args.host_frames} "
                  "frames after a dropped first one): compositing rounds / composite / gather, ms"
                  + f"; {cores} cores, so ranks > {cores} are oversubscribed and time-sliced "
                  f"(labelled); the load average was {load:.1f} when these runs began, so other "
                  "jobs shared the cores too: noisy, compare within a row", "",
                  "| image | ranks | scheme | dense: rounds / composite / gather | sparse: rounds / "
                  "composite / gather | MB dense / sparse |", "|---|---|---|---|---|---|"]
        for size in images:
            for n in host_ranks:
                for scheme in SCHEMES:
                    pair = {r["sparse"]: r for r in host_rows
                            if r["image"] == size and r["nodes"] == n and r["scheme"] == scheme}
                    if len(pair) != 2:
                        continue
                    label = f"{n} (oversubscribed)" if n > cores else str(n)
                    cells = [f"{pair[s]['wall_redistribution_ms']:.2f} / {pair[s]['wall_composite_ms']:.2f} / "
                             f"{pair[s]['wall_gather_ms']:.2f}" for s in LAYOUTS]
                    notes.append(f"| {size} | {label} | {pair['off']['composite']} | {cells[0]} | {cells[1]} | "
                                 f"{pair['off']['bytes'] / 1e6:.3f} / {pair['on']['bytes'] / 1e6:.3f} |")
    dr.write_markdown(Path(f"{stem}.md"), "Compositing strategies: direct send, binary swap, radix-k; "
                      "dense and sparse", header, cols, table, notes)

    if rows:
        fig, axes = plt.subplots(len(images), 3, figsize=(16, 4.2 * len(images)), squeeze=False)
        colours = dict(zip(SCHEMES, ("tab:blue", "tab:green", "tab:purple")))
        for i, size in enumerate(images):
            for scheme in SCHEMES:
                for sparse, style in (("off", "o-"), ("on", "s--")):
                    sub = [r for r in rows if r["image"] == size and r["scheme"] == scheme
                           and r["sparse"] == sparse]
                    n = [r["nodes"] for r in sub]
                    label = f"{scheme}{' sparse' if sparse == 'on' else ''}"
                    kw = {"color": colours[scheme], "label": label}
                    axes[i][0].plot(n, [r["bytes"] / 1e6 for r in sub], style, **kw)
                    axes[i][1].plot(n, [r["routed_ms"] for r in sub], style, **kw)
                    axes[i][2].plot(n, [total_ms(r) for r in sub], style, **kw)
            axes[i][0].set(xlabel="nodes", ylabel="MB per frame", yscale="log",
                           title=f"{size}² bytes of the compositing rounds")
            axes[i][1].set(xlabel="nodes", ylabel="routed Delta ms", yscale="log",
                           title=f"{size}² routed time of the rounds")
            axes[i][2].set(xlabel="nodes", ylabel="ms", yscale="log",
                           title=f"{size}² rounds + i860 merge + gather (routed)")
            for ax in axes[i]:
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(f"{stem}.png", dpi=110)
    print(f"wrote {stem}.csv, {stem}.md" + (f", {stem}.png" if rows else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
