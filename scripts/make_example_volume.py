#!/usr/bin/env python3
"""Writes a small CT-like head phantom to try deltacast on your own kind of data.

A head in air (-1000 HU) on a 96 x 80 x 64 lattice with 1 x 1 x 1.5 mm voxels (z up, the face
toward -y): skin and soft tissue (+40 HU) with a nose, ears, chin and neck; a skull (cortical
bone +1400 HU round a +700 HU diploe) with eye sockets holding the eyes (+15 HU) and the nose's
opening; a brain (+35 HU); a jaw, teeth (+1800 HU) and a cervical spine (vertebrae
+900 HU between discs). Every
boundary is a smooth step of the distance to it (about 2 mm wide, as a scanner's blur makes
it), not a voxel staircase, so gradients and shaded renderings look like those of a scan.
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
BLUR_MM = 0.6  # the smooth step's scale: 10 % to 90 % over 2.6 mm


def step(depth_mm: float) -> float:
    """0 outside, 1 inside, smooth across the boundary (depth > 0 inside)."""
    x = depth_mm / BLUR_MM
    if x > 30.0:
        return 1.0
    if x < -30.0:
        return 0.0
    return 1.0 / (1.0 + math.exp(-x))


def ellipsoid(p, centre, radii) -> float:
    """Approximate depth inside an ellipsoid, mm (negative outside)."""
    r = math.sqrt(sum(((p[a] - centre[a]) / radii[a]) ** 2 for a in range(3)))
    return (1.0 - r) * min(radii)


def mix(value: float, inside: float, weight: float) -> float:
    return value + (inside - value) * weight


def sphere(p, centre, radius) -> float:
    return radius - math.dist(p, centre)


# Teeth: (centre, radius) along the upper and the lower arch, front halves.
TEETH = [((48.0 + r * math.sin(t), cy - r * math.cos(t), z), 1.9)
         for (r, cy, z) in ((14.5, 38.0, 33.0), (16.0, 40.0, 29.6))
         for t in (math.radians(-75.0 + 150.0 * n / 9.0) for n in range(10))]


def hounsfield(p) -> float:
    """Value at a point (mm) of the 96 x 80 x 96 mm box."""
    x, y, z = p
    head_c, head_r = (48.0, 42.0, 54.0), (34.0, 32.0, 38.0)
    # Skin: the union of head, nose, ears, chin and neck (the deepest of their depths).
    neck = min((1.0 - math.hypot((x - 48.0) / 18.0, (y - 48.0) / 16.0)) * 16.0, 34.0 - z)
    body = max(ellipsoid(p, head_c, head_r),
               ellipsoid(p, (48.0, 13.0, 46.0), (5.5, 9.0, 10.0)),   # nose
               ellipsoid(p, (14.5, 46.0, 52.0), (3.5, 8.0, 12.0)),   # ears
               ellipsoid(p, (81.5, 46.0, 52.0), (3.5, 8.0, 12.0)),
               ellipsoid(p, (48.0, 25.0, 26.0), (13.0, 9.0, 8.0)),   # chin
               neck)
    if body < -6.0:
        return -1000.0
    v = mix(-1000.0, 40.0, step(body))
    # Brain inside the skull; the skull 6 mm thick under 4 mm of scalp, open below the face and
    # the ears, with eye sockets and the nose's opening.
    skull_out = ellipsoid(p, head_c, (30.0, 28.0, 34.0))
    skull_in = ellipsoid(p, head_c, (24.0, 22.0, 28.0))
    v = mix(v, 35.0, step(skull_in))
    sockets = max(ellipsoid(p, (37.0, 17.0, 57.0), (7.5, 8.0, 6.5)),
                  ellipsoid(p, (59.0, 17.0, 57.0), (7.5, 8.0, 6.5)))
    nasal = ellipsoid(p, (48.0, 14.0, 44.0), (4.5, 9.0, 6.5))
    base = z - 30.0 - 0.2 * (y - 14.0)
    shell = min(skull_out, -skull_in, -sockets, -nasal, base)
    if shell > -6.0:
        bone = mix(1400.0, 700.0, step(shell - 2.2))  # cortical tables round the diploe
        v = mix(v, bone, step(shell))
    for cx in (37.0, 59.0):  # eyes in their sockets
        v = mix(v, 15.0, step(ellipsoid(p, (cx, 15.5, 57.0), (5.5, 5.5, 5.5))))
    # Jaw: a U-shaped bar round the front of the mouth, its branches rising back to the ears.
    jx, jy = x - 48.0, y - 40.0
    if jy < 0.0:
        bar = 3.5 - math.hypot(math.hypot(jx, jy) - 17.0, z - 25.0)
    elif jy < 12.0:
        bar = 3.5 - math.hypot(abs(jx) - 17.0, z - 25.0 - 1.6 * jy)
    else:
        bar = -99.0
    if bar > -6.0:
        v = mix(v, 1300.0, step(bar))
    if 20.0 < y < 40.0 and 26.0 < z < 36.0:
        for centre, radius in TEETH:
            v = mix(v, 1800.0, step(sphere(p, centre, radius)))
    # Cervical spine: vertebral bodies 4.5 mm high between 1.5 mm discs, up to the skull.
    column = min(6.0 - math.hypot(x - 48.0, y - 54.0), 36.0 - z)
    if column > -6.0:
        disc = 0.75 - abs(((z + 3.0) % 6.0) - 3.0)
        v = mix(v, 80.0, step(column))
        v = mix(v, 900.0, step(min(column, -disc)))
    return v


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("example"), help="folder to write into")
    a = parser.parse_args()
    nx, ny, nz = DIMS
    values = array.array("h")
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                p = ((i + 0.5) * SPACING[0], (j + 0.5) * SPACING[1], (k + 0.5) * SPACING[2])
                values.append(int(round(hounsfield(p))))
    if sys.byteorder != "little":
        values.byteswap()
    data = values.tobytes()
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "phantom_ct.raw").write_bytes(data)
    header = (
        "NRRD0004\n"
        "# CT-like head phantom written by scripts/make_example_volume.py\n"
        "type: int16\ndimension: 3\n"
        f"sizes: {nx} {ny} {nz}\n"
        f"spacings: {SPACING[0]} {SPACING[1]} {SPACING[2]}\n"
        "endian: little\nencoding: raw\n\n"
    )
    (a.out / "phantom_ct.nrrd").write_bytes(header.encode() + data)
    print(f"wrote {a.out / 'phantom_ct.raw'} and {a.out / 'phantom_ct.nrrd'}: "
          f"{nx}x{ny}x{nz} int16, spacing {SPACING[0]},{SPACING[1]},{SPACING[2]}, "
          f"{min(values)} to {max(values)} HU")
    return 0


if __name__ == "__main__":
    sys.exit(main())
