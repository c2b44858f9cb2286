#!/usr/bin/env python3
"""Peak memory per rank for a volume read per block: 512^3 float32 (512 MiB) at 8 ranks.

Writes a raw float32 volume (a few Gaussian blobs) to a temporary folder, renders one frame of it
with `mpirun -np 8 deltacast --volume FILE.raw --dims N,N,N --type float32 --frames 1 --no-output
--report ...`, and compares each rank's peak resident set size (getrusage ru_maxrss, in the report
as peak_rss_bytes_by_rank) with the block it holds (its 1/8 of the volume plus ghost voxels) and
with the whole volume. A run of the same program on a 16^3 file gives the process's baseline
(MPI, libraries, image buffers), which is subtracted to show what the data costs.

Usage: scripts/memory_per_rank.py [--size 512] [--ranks 8] [--deltacast PATH] [--out results]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import deltacast_runs as dr  # noqa: E402

MIB = 1024.0 * 1024.0
GHOST_VOXELS = 3  # VoxelBlock::ghost_for_reach(0.5 voxel step) = ceil(0.5) + 2


def write_volume(path: Path, n: int) -> None:
    """Gaussian blobs on an n^3 float32 lattice, written z-slab by z-slab (little endian)."""
    axis = (np.arange(n, dtype=np.float32) + 0.5) / n
    y, x = np.meshgrid(axis, axis, indexing="ij")
    blobs = [((0.35, 0.4, 0.45), 0.12, 1.0), ((0.7, 0.6, 0.55), 0.08, 0.8),
             ((0.5, 0.75, 0.3), 0.06, 0.9)]
    with open(path, "wb") as f:
        for k in range(n):
            z = axis[k]
            slab = np.zeros((n, n), dtype=np.float32)
            for (cx, cy, cz), sigma, amp in blobs:
                r2 = (x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2
                slab += amp * np.exp(-r2 / (2.0 * sigma * sigma)).astype(np.float32)
            f.write(slab.astype("<f4").tobytes())


def block_ranges(dim: int, count: int):
    """[begin, end) of each block along one axis, as block_begin() in the volume library."""
    begin = lambda i: i * (dim // count) + min(i, dim % count)  # noqa: E731
    return [(begin(i), begin(i + 1)) for i in range(count)]


def stored_bytes(n: int, counts, rank: int, ghost: int) -> int:
    """Bytes of rank's block plus ghosts (clipped to the volume), float32, blocks in x,y,z order."""
    bx, by, bz = counts
    index = (rank % bx, (rank // bx) % by, rank // (bx * by))
    size = 1
    for axis, c in zip(index, counts):
        lo, hi = block_ranges(n, c)[axis]
        size *= min(hi + ghost, n) - max(lo - ghost, 0)
    return 4 * size


def run(binary: Path, ranks: int, volume: Path, n: int, blocks: str) -> dict:
    args = ["--volume", str(volume), "--dims", f"{n},{n},{n}", "--type", "float32",
            "--blocks", blocks, "--frames", "1", "--no-output"]
    return dr.run_deltacast(binary, ranks, args)["frames"][0]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512, help="voxels along each axis")
    parser.add_argument("--ranks", type=int, default=8, help="ranks (blocks 2x2x2 at 8)")
    parser.add_argument("--deltacast", type=Path, default=dr.default_binary())
    parser.add_argument("--out", type=Path, default=dr.ROOT / "results")
    a = parser.parse_args()
    counts = {1: (1, 1, 1), 2: (2, 1, 1), 4: (2, 2, 1), 8: (2, 2, 2), 27: (3, 3, 3),
              64: (4, 4, 4)}.get(a.ranks)
    if counts is None:
        parser.error("give --ranks 1, 2, 4, 8, 27 or 64")
    blocks = ",".join(str(c) for c in counts)
    n = a.size
    volume_bytes = 4 * n ** 3

    with tempfile.TemporaryDirectory(prefix="deltacast_memory.") as tmp:
        small = Path(tmp) / "small.raw"
        write_volume(small, 16)
        print(f"baseline: {a.ranks} ranks on a 16^3 volume", file=sys.stderr)
        base = run(a.deltacast, a.ranks, small, 16, blocks)
        big = Path(tmp) / f"volume_{n}.raw"
        print(f"writing {big} ({volume_bytes / MIB:.0f} MiB)", file=sys.stderr)
        write_volume(big, n)
        print(f"rendering {n}^3 at {a.ranks} ranks", file=sys.stderr)
        frame = run(a.deltacast, a.ranks, big, n, blocks)

    baseline = base["peak_rss_bytes_by_rank"]
    peaks = frame["peak_rss_bytes_by_rank"]
    rows = []
    for rank, (peak, b) in enumerate(zip(peaks, baseline)):
        block = stored_bytes(n, counts, rank, GHOST_VOXELS)
        data = peak - b
        rows.append([rank, f"{peak / MIB:.1f}", f"{b / MIB:.1f}", f"{data / MIB:.1f}",
                     f"{block / MIB:.1f}", f"{data / block:.2f}", f"{peak / volume_bytes:.3f}"])
    worst = max(peaks)
    header = [
        f"volume: {n}^3 float32 raw, {volume_bytes / MIB:.0f} MiB; {a.ranks} ranks, blocks "
        f"{blocks.replace(',', 'x')}, {GHOST_VOXELS} ghost voxels per inner face; 1 frame, 256x256",
        f"volume / {a.ranks} = {volume_bytes / a.ranks / MIB:.1f} MiB per rank",
        f"machine: {dr.machine_line()}",
        "peak RSS: getrusage ru_maxrss of each rank's process after the frame (the report's "
        "peak_rss_bytes_by_rank); baseline: the same run on a 16^3 volume",
        f"largest rank: {worst / MIB:.1f} MiB = {worst / volume_bytes:.3f} of the whole volume",
    ]
    notes = [
        "The data a rank holds (peak minus baseline) is its stored block (owned voxels plus "
        "ghosts, float32) plus its min/max octree and the image buffers, so the ratio to the "
        "block stays a little above 1 and does not grow with the volume: each rank reads only "
        "its block with positioned reads, never the whole file.",
        "",
        "Made by `scripts/memory_per_rank.py`.",
    ]
    dr.write_markdown(a.out / "memory_per_rank.md", "Peak memory per rank",
                      header, ["rank", "peak RSS MiB", "baseline MiB", "data MiB (peak - baseline)",
                               "block + ghosts MiB", "data / block", "peak / volume"],
                      rows, notes)
    print((a.out / "memory_per_rank.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
