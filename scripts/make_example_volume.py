#!/usr/bin/env python3
"""Writes a small CT-like phantom to try deltacast on your own kind of data.

A head-sized ellipsoid of soft tissue (+40 HU) in air (-1000 HU) with a skull shell (+1200 HU)
and a denser bony ridge (+1800 HU), on a 96 x 80 x 64 lattice with 1 x 1 x 1.5 voxel spacing, as
  DIR/phantom_ct.raw   int16, little endian, no header (--dims 96,80,64 --type int16
                       --spacing 1,1,1.5)
  DIR/phantom_ct.nrrd  the same values as an attached-header NRRD (type, sizes, spacings and
                       endian in the header, so deltacast needs no other option)
Only the Python standard library is used.

Usage: scripts/make_example_volume.py [--out DIR]   (default: example)
"""

import argparse
import array
import math
import sys
from pathlib import Path

DIMS = (96, 80, 64)
SPACING = (1.0, 1.0, 1.5)


def hounsfield(x: float, y: float, z: float) -> int:
    """Value at a point of the unit cube (x, y, z in [0, 1])."""
    dx, dy, dz = x - 0.5, y - 0.5, z - 0.5
    outer = (dx / 0.45) ** 2 + (dy / 0.40) ** 2 + (dz / 0.42) ** 2
    if outer > 1.0:
        return -1000
    skull = math.sqrt((dx / 0.38) ** 2 + (dy / 0.33) ** 2 + (dz / 0.36) ** 2)
    value = 40
    if 0.86 <= skull <= 1.0:
        value = 1200
    ridge = (dy + 0.1) ** 2 + (dz * 0.6) ** 2
    if ridge < 0.004 and abs(dx) < 0.3:
        value = 1800
    return value


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("example"), help="folder to write into")
    a = parser.parse_args()
    nx, ny, nz = DIMS
    values = array.array("h")
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                values.append(hounsfield((i + 0.5) / nx, (j + 0.5) / ny, (k + 0.5) / nz))
    if sys.byteorder != "little":
        values.byteswap()
    data = values.tobytes()
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "phantom_ct.raw").write_bytes(data)
    header = (
        "NRRD0004\n"
        "# CT-like phantom written by scripts/make_example_volume.py\n"
        "type: int16\ndimension: 3\n"
        f"sizes: {nx} {ny} {nz}\n"
        f"spacings: {SPACING[0]} {SPACING[1]} {SPACING[2]}\n"
        "endian: little\nencoding: raw\n\n"
    )
    (a.out / "phantom_ct.nrrd").write_bytes(header.encode() + data)
    print(f"wrote {a.out / 'phantom_ct.raw'} and {a.out / 'phantom_ct.nrrd'}: "
          f"{nx}x{ny}x{nz} int16, spacing {SPACING[0]},{SPACING[1]},{SPACING[2]}, "
          "-1000 to 1800 HU")
    return 0


if __name__ == "__main__":
    sys.exit(main())
