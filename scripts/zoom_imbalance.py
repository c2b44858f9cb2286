#!/usr/bin/env python3
"""The load imbalance of the zoom-to-block camera path (README "Camera paths", the paper's
Sec. 4.3.3): per frame, the render imbalance (max over mean over the ranks) of

- the measured render CPU time (`render_imbalance` of the report, --node host), over --runs runs
  of the path: its min, median and max, since it varies from run to run;
- the node model's charge for the render phase (--node i860: the counts priced by the 40 MHz
  i860's costs, plus its fixed frame_s per frame), and the same without frame_s (the counted work
  alone): both deterministic, computed from the report's per-rank counts;
- the samples taken.

The counts are checked to be the same in every run. Writes zoom_imbalance.md and .csv.

Usage: scripts/zoom_imbalance.py [--runs 5] [--frames 12] [--ranks 8] [--volume gaussian:128]
                                 [--quick] [--deltacast PATH] [--out results]
"""

import argparse
import csv
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

PATH = dr.ROOT / "data" / "paths" / "zoom_to_block.path"
# The render counts and the node costs that price them (node_model.h, charge_render).
RENDER_KEYS = {"rays_cast": "ray_s", "samples": "sample_s", "shadings": "shading_s",
               "interpolated_px": "interpolated_s", "packed_px": "pack_s"}


def imbalance(values) -> float:
    values = list(values)
    mean = sum(values) / len(values)
    return max(values) / mean if mean > 0 else 1.0


def per_rank_work(frame: dict, costs: dict) -> list:
    by = frame["counts_by_rank"]
    ranks = len(by["samples"])
    return [sum(by[k][r] * costs[c] for k, c in RENDER_KEYS.items()) for r in range(ranks)]


def counts_of(report: dict) -> list:
    return [f["counts_by_rank"] for f in report["frames"]]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="measured runs of the path")
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--ranks", type=int, default=8)
    parser.add_argument("--volume", default="gaussian:128")
    parser.add_argument("--quick", action="store_true", help="2 runs; writes to results/quick/")
    parser.add_argument("--deltacast", type=Path, default=dr.default_binary())
    parser.add_argument("--out", type=Path, default=None)
    a = parser.parse_args()
    runs = 2 if a.quick else a.runs
    if runs < 1 or a.frames < 2:
        sys.exit("zoom_imbalance.py: give --runs >= 1 and --frames >= 2")
    common = ["--camera-path", str(PATH), "--frames", str(a.frames), "--volume", a.volume,
              "--no-output"]
    measured = [dr.run_deltacast(a.deltacast, a.ranks, common) for _ in range(runs)]
    modelled = dr.run_deltacast(a.deltacast, a.ranks, common + ["--node", "i860"])
    for report in measured:
        if counts_of(report) != counts_of(modelled):
            sys.exit("zoom_imbalance.py: the per-rank counts differ between runs")
    costs = modelled["node_costs"]
    rows = []
    for i, f in enumerate(modelled["frames"]):
        cpu = sorted(r["frames"][i]["render_imbalance"] for r in measured)
        work = per_rank_work(f, costs)
        charged = [w + costs["frame_s"] for w in work]
        rows.append([i, f"{cpu[0]:.2f}", f"{statistics.median(cpu):.2f}", f"{cpu[-1]:.2f}",
                     f"{imbalance(charged):.2f}", f"{imbalance(work):.2f}",
                     f"{imbalance(f['counts_by_rank']['samples']):.2f}"])
    columns = ["frame", "cpu min", "cpu median", "cpu max", "i860 charged", "i860 work",
               "samples"]
    out = dr.results_folder(a.out, a.quick)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "zoom_imbalance.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([c.replace(" ", "_") for c in columns])
        w.writerows(rows)
    command = (f"scripts/zoom_imbalance.py --runs {runs} --frames {a.frames} --ranks {a.ranks} "
               f"--volume {a.volume}")
    dr.write_markdown(
        out / "zoom_imbalance.md", "Render imbalance along the zoom-to-block path",
        [f"`{command}` on {dr.machine_line()}",
         f"{a.ranks} ranks, {a.volume}, data/paths/zoom_to_block.path over {a.frames} frames, "
         "the default iso rendering, 256x256",
         "imbalance = max over mean over the ranks of the render phase, per frame",
         f"cpu: measured render CPU time (--node host), min / median / max over {runs} runs "
         "(ranks share the cores here: more ranks than cores)",
         "i860 charged: the node model's render charge from the counts (deterministic), with its "
         f"fixed {costs['frame_s'] * 1e3:.1f} ms per frame; i860 work: the same without it; "
         "samples: the samples taken"],
        columns, rows)
    print((out / "zoom_imbalance.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
