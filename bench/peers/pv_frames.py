"""pvbatch side of bench/peers/peers_bench.py: the side-by-side scene in ParaView, timed.

Run as `mpirun -np N pvbatch pv_frames.py --raw FILE --size N --mode iso|dvr --frames K --out J`
(under xvfb-run). Rank 0 renders frame 0 untimed, then K frames turning 5 deg about +z, and writes
JSON: frame_ms (the mean Render() time) and IceT's own timers from every rank's timer log
(icet_times below).
"""
import argparse
import json
import math
import os
import sys
import time

from paraview import servermanager as sm
from paraview import simple as pv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers_bench as scene  # noqa: E402  (the scene's constants and camera, one definition)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--raw", required=True)
    p.add_argument("--size", type=int, required=True)
    p.add_argument("--mode", choices=["iso", "dvr"], required=True)
    p.add_argument("--frames", type=int, default=10)
    p.add_argument("--image", type=int, default=256)
    p.add_argument("--out", required=True)
    p.add_argument("--png")
    a = p.parse_args()
    n = a.size

    reader = pv.ImageReader(FileNames=[a.raw])
    reader.DataScalarType = "float"
    reader.DataByteOrder = "LittleEndian"
    reader.DataExtent = [0, n - 1, 0, n - 1, 0, n - 1]
    reader.DataSpacing = [1.0 / n] * 3
    reader.DataOrigin = [0.5 / n] * 3
    reader.UpdatePipeline()

    view = pv.CreateRenderView()
    view.ViewSize = [a.image, a.image]
    view.Background = [0.0, 0.0, 0.0]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    disp = pv.Show(reader, view)
    disp.SetRepresentationType("Volume")
    disp.VolumeRenderingMode = "Ray Cast Only"
    pv.ColorBy(disp, ("POINTS", "ImageFile"))
    lut = pv.GetColorTransferFunction("ImageFile")
    pwf = pv.GetOpacityTransferFunction("ImageFile")
    lut.ColorSpace = "RGB"
    lut.AutomaticRescaleRangeMode = "Never"
    pwf.AllowDuplicateScalars = 1
    if a.mode == "dvr":
        rgb = []
        for value, c in scene.DVR_COLOURS:
            rgb += [value, *c]
        lut.RGBPoints = rgb
        opacity = [0.0, 0.0, 0.5, 0.0]
        for value, o in scene.DVR_OPACITY:
            opacity += [value, o, 0.5, 0.0]
        disp.Shade = 0
        disp.ScalarOpacityUnitDistance = scene.OPACITY_UNIT
    else:
        c = scene.ISO_COLOUR
        lut.RGBPoints = [0.0, *c, 2.0, *c]
        below = math.nextafter(scene.ISO_VALUE, 0.0)
        opacity = [0.0, 0.0, 0.5, 0.0, below, 0.0, 0.5, 0.0, scene.ISO_VALUE, 1.0, 0.5, 0.0,
                   2.0, 1.0, 0.5, 0.0]
        disp.Shade = 1
        disp.Ambient = scene.ISO_LIGHT["ambient"]
        disp.Diffuse = scene.ISO_LIGHT["diffuse"]
        disp.Specular = scene.ISO_LIGHT["specular"]
        disp.SpecularPower = scene.ISO_LIGHT["power"]
    pwf.Points = opacity
    lut.ScalarRangeInitialized = 1
    pwf.ScalarRangeInitialized = 1
    disp.ScalarOpacityFunction = pwf
    view.UseLight = 0  # no light kit: one headlight
    light = pv.AddLight(view=view)
    light.Coords = "Camera"  # at the eye, looking where it looks: a headlight
    light.Type = "Directional"
    light.Position = [0.0, 0.0, 1.0]
    light.FocalPoint = [0.0, 0.0, 0.0]
    light.Intensity = 1.0

    camera = view.GetActiveCamera()
    camera.SetFocalPoint(*scene.FOCAL)
    camera.SetViewUp(0.0, 0.0, 1.0)
    camera.SetViewAngle(30.0)

    def render(frame):
        camera.SetPosition(*scene.eye_of_frame(frame))
        camera.SetViewUp(0.0, 0.0, 1.0)
        view.CenterOfRotation = list(scene.FOCAL)
        pv.Render(view)

    render(0)
    if a.png:
        pv.SaveScreenshot(a.png, view, ImageResolution=[a.image, a.image])
    render(0)

    from paraview.benchmark import logbase
    logbase.maximize_logs()
    start = time.perf_counter()
    for f in range(1, a.frames + 1):
        render(f)
    frame_ms = 1e3 * (time.perf_counter() - start) / a.frames
    result = {"frame_ms": frame_ms, "ranks": sm.ActiveConnection.GetNumberOfDataPartitions()}
    result.update(icet_times(a.frames))
    with open(a.out, "w") as f:
        json.dump(result, f)


def icet_times(frames):
    """IceT's own timers of the last `frames` frames in every rank's timer log: per frame, the
    composite + collect time, min and max over the ranks (the max includes waiting for the slowest
    rank's render; the min is the rank that waited least), and the render time; means over the
    frames, ms. Empty with one rank (no IceT compositing)."""
    from paraview.benchmark import logbase
    logbase.get_logs()
    per_rank = []
    for log in logbase.logs:
        renders, current = [], None
        for line in log.lines:
            text = line.strip()
            if text.startswith("Still Render,"):
                current = {}
                renders.append(current)
            elif text.startswith("ICET_") and current is not None:
                name, seconds = text.split(",")[0], float(text.split(",")[1].split()[0])
                current[name] = current.get(name, 0.0) + seconds
        renders = [r for r in renders if "ICET_COMPOSITE_TIME" in r]
        if len(renders) >= frames:
            per_rank.append(renders[-frames:])
    if not per_rank:
        return {}
    out = {}
    for key, names in (("icet", ("ICET_COMPOSITE_TIME", "ICET_COLLECT_TIME")),
                       ("icet_render", ("ICET_RENDER_TIME",))):
        mins, maxs = [], []
        for f in range(frames):
            v = [sum(rank[f].get(n, 0.0) for n in names) for rank in per_rank]
            mins.append(min(v))
            maxs.append(max(v))
        out[f"{key}_min_ms"] = 1e3 * sum(mins) / frames
        out[f"{key}_max_ms"] = 1e3 * sum(maxs) / frames
    out["icet_ranks_logged"] = len(per_rank)
    return out


if __name__ == "__main__":
    main()
