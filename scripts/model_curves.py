#!/usr/bin/env python3
"""The paper's model curves: image partition (eqs. 5-7) against object partition (eqs. 8-13).

Runs deltacast-model (deltacast's own network_model.h) and plots redistribution times on 2D and 3D
meshes (a) for a fixed data size as n grows and (b) as data and nodes grow together (32^3 samples
per node, p^(1/2) = 2 d^(1/3)), and checks the paper's statement that the object partition is
lower by a factor proportional to (d/n)^(1/3).

Usage: scripts/model_curves.py [--model PATH] [--out results]
"""

import argparse
import csv
import io
import statistics
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402


def run_model(model: Path, args: list) -> list:
    out = subprocess.run([str(model)] + args, capture_output=True, text=True, check=True).stdout
    return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(out))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", type=Path, default=dr.ROOT / "build" / "src" / "sim" / "deltacast-model")
    ap.add_argument("--out", type=Path, default=dr.ROOT / "results")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    ns = [8, 27, 64, 125, 216, 512, 1000, 4096]
    common = ["--bytes-per-voxel", "1", "--bytes-per-pixel", "4", "--c", "25"]
    fixed = run_model(args.model, ["--n", ",".join(map(str, ns)), "--d", "256", "--screen", "256"] + common)
    cached = run_model(args.model, ["--n", ",".join(map(str, ns)), "--d", "256", "--screen", "256",
                                    "--h", "0.9"] + common)
    scaled = []
    for n in ns:
        edge = 32 * round(n ** (1.0 / 3.0))
        scaled += run_model(args.model, ["--n", str(n), "--d", str(edge), "--screen", "0"] + common)

    stem = args.out / "model_curves"
    with open(f"{stem}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case"] + list(fixed[0].keys()))
        for case, rows in (("fixed_d256", fixed), ("fixed_d256_h0.9", cached), ("scaled_32cubed_per_node", scaled)):
            for r in rows:
                w.writerow([case] + list(r.values()))

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    n = [r["n"] for r in fixed]
    ax1.plot(n, [1e3 * r["image_2d_s_eq6"] for r in fixed], "o-", label="image partition, 2D mesh (eq. 6), r = 1")
    ax1.plot(n, [1e3 * r["image_3d_s_eq7"] for r in fixed], "o--", label="image partition, 3D mesh (eq. 7), r = 1")
    ax1.plot(n, [1e3 * r["image_2d_s_eq6"] for r in cached], "^-", label="image partition, 2D, cache h = 0.9")
    ax1.plot(n, [1e3 * r["object_2d_s_eq9"] for r in fixed], "s-", label="object partition, 2D mesh (eq. 9)")
    ax1.plot(n, [1e3 * r["object_3d_s_eq10"] for r in fixed], "s--", label="object partition, 3D mesh (eq. 10)")
    ax1.set(xscale="log", yscale="log", xlabel="nodes n", ylabel="redistribution time (ms)",
            title="(a) d = 256^3 samples, p = 256^2 pixels")
    n = [r["n"] for r in scaled]
    ax2.plot(n, [1e3 * r["image_2d_s_eq6"] for r in scaled], "o-", label="image partition, 2D (eq. 6)")
    ax2.plot(n, [1e3 * r["image_3d_s_eq7"] for r in scaled], "o--", label="image partition, 3D (eq. 7)")
    ax2.plot(n, [1e3 * r["object_scaled_2d_s_eq12"] for r in scaled], "s-", label="object partition, 2D (eq. 12)")
    ax2.plot(n, [1e3 * r["object_scaled_3d_s_eq13"] for r in scaled], "s--", label="object partition, 3D (eq. 13)")
    ax2.set(xscale="log", yscale="log", xlabel="nodes n (d = 32^3 n samples, p^(1/2) = 2 d^(1/3))",
            ylabel="redistribution time (ms)", title="(b) data and nodes grow together")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle("The model: c = 25 MB/s, 1 byte per sample, 4 bytes per pixel, loads 0.3 (mesh)")
    fig.tight_layout()
    fig.savefig(f"{stem}.png", dpi=110)

    # Checks of the paper's statements, computed from the table.
    grid = run_model(args.model, ["--n", ",".join(map(str, ns)), "--d", "64,128,256,512,1024",
                                  "--screen", "0"] + common)
    factor = [r["ratio_image_to_object_2d"] / r["d_over_n_cuberoot"] for r in grid]
    spread = (max(factor) - min(factor)) / statistics.mean(factor)
    img_rising = all(b["image_2d_s_eq6"] > a["image_2d_s_eq6"] for a, b in zip(scaled, scaled[1:]))
    obj_rising = all(b["object_scaled_2d_s_eq12"] > a["object_scaled_2d_s_eq12"] for a, b in zip(scaled, scaled[1:]))
    fixed_falls = all(b["object_2d_s_eq9"] < a["object_2d_s_eq9"] for a, b in zip(fixed, fixed[1:]))
    image_fixed_falls = all(b["image_2d_s_eq6"] < a["image_2d_s_eq6"] for a, b in zip(fixed, fixed[1:]))
    lower_everywhere = all(r["object_2d_s_eq9"] < r["image_2d_s_eq6"] for r in fixed)
    crossing = next((int(c["n"]) for c, f in zip(cached, fixed) if c["image_2d_s_eq6"] < f["object_2d_s_eq9"]), None)
    rows = [[int(r["n"]), int(r["d_edge"]), f"{1e3 * r['image_2d_s_eq6']:.2f}", f"{1e3 * r['image_3d_s_eq7']:.2f}",
             f"{1e3 * r['object_scaled_2d_s_eq12']:.2f}", f"{1e3 * r['object_scaled_3d_s_eq13']:.2f}",
             f"{r['ratio_image_to_object_2d']:.1f}", f"{r['d_over_n_cuberoot']:.0f}"] for r in scaled]
    notes = [
        f"- object partition time falls as n grows for a fixed p (eq. 9, panel a): {'yes' if fixed_falls else 'no'}",
        f"- image partition time falls as n grows for a constant d (Sec. 4.1.2 b): {'yes' if image_fixed_falls else 'no'}",
        f"- object partition below image partition at every n for d = 256^3: {'yes' if lower_everywhere else 'no'}",
        f"- with d and n grown together both rise (Sec. 4.1.2 a, eqs. 12-13): image {'yes' if img_rising else 'no'}, "
        f"object {'yes' if obj_rising else 'no'}",
        f"- image/object time ratio proportional to (d/n)^(1/3) (Sec. 4.3.2), over n = 8..4096 and d = 64^3..1024^3 "
        f"with p^(1/2) = 2 d^(1/3): ratio / (d/n)^(1/3) = "
        f"{min(factor):.4f}..{max(factor):.4f} (spread {100 * spread:.1f}%): {'yes' if spread < 0.05 else 'no'}; the constant "
        f"is 1/16 here from 4 bytes per pixel over 1 per sample and p = 4 d^(2/3)",
        "- the crossover (Sec. 7: image partitions with large caches against object partitions): with a cache hit "
        "ratio of 0.9 (r = n h) the image partition's eq. 6 time falls below the object partition's eq. 9 time "
        + (f"from n = {crossing} on (panel a)" if crossing else "at no n of panel a"),
    ]
    dr.write_markdown(
        Path(f"{stem}.md"), "Model curves: image partition (eqs. 5-7) against object partition (eqs. 8-13)",
        [f"machine: {dr.machine_line()} (no clock involved: the model's formulas, from deltacast-model)",
         "parameters: c = 25 MB/s, load 0.3 (mesh), 1 byte per sample, 4 bytes per pixel, r = 1 unless said",
         "table: data and nodes grown together, 32^3 samples per node, p^(1/2) = 2 d^(1/3)"],
        ["n", "d edge", "image 2D ms (eq. 6)", "image 3D ms (eq. 7)", "object 2D ms (eq. 12)",
         "object 3D ms (eq. 13)", "image / object (2D)", "(d/n)^(1/3)"], rows, notes)
    print(f"wrote {stem}.csv, {stem}.md, {stem}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
