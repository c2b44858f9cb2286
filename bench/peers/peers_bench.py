#!/usr/bin/env python3
"""deltacast side by side with VTK's fixed-point ray caster and ParaView's pvbatch (IceT).

The scene (the one such comparisons use): float32 on an N^3 grid over [0,1]^3 sampled at voxel
centres (i+0.5)/N, the sum of A exp(-d^2/(2 sigma^2)) over three points and two segments; a
perspective camera (view angle 30 deg, focal point the cube's centre, up +z, the eye at
(sqrt(3)/2)/sin(15 deg) along normalize(1,0.8,0.6)) turned 5 deg about +z per frame; a 256^2
image; a sample step of half a voxel.

  dvr: opacity 0 up to 0.2, linear to 1 at 1.0; colours 0.2 -> (0.23,0.30,0.75), 0.6 ->
       (0.87,0.87,0.87), 1.0 -> (0.71,0.02,0.15), clamped; opacity unit distance 0.1; no shading.
  iso: opacity step at 0.5 (VTK: a composite ray cast whose opacity jumps to 1 at 0.5; deltacast:
       its isosurface mode at 0.5), colour (1,0.8,0.5), ambient 0.2, diffuse 0.7, specular 0.3,
       power 20, headlight.

Every tool reads the same raw float32 volume that this script writes. Sections:

  render    VTK 9's vtkFixedPointVolumeRayCastMapper (PyPI vtk, offscreen through OSMesa) and
            deltacast on one rank, in the same run, alternating, for each size, mode and thread
            count: ms per frame and deltacast's fraction of VTK's time. The frames of 192^3 (or
            the size nearest it) are saved side by side in bench/peers/ as PNG.
  shading   deltacast's dvr with --shade on against --shade off, alternating, for each size and
            thread count: the render phase's ratio.
  frames    whole frames at 1 and 2 ranks against pvbatch with IceT (Debian's paraview, offscreen
            under Xvfb); skipped with a note when pvbatch is absent.
  composite IceT's compositing time alone (pvbatch's timer log: IceT's composite and collect
            times per frame) on 2 and 4 ranks, 256^2, next to deltacast's redistribution +
            composite + gather phases (--report) for direct send, binary swap and radix-k, each
            dense and with --sparse on.

The first run makes a venv under bench/peers/.venv (vtk, numpy, OpenEXR from PyPI) and installs
Debian's libosmesa6 when it is missing; the frames and composite sections need Debian's paraview
and xvfb (installed with --install-paraview) and run pvbatch under an Xvfb server of their own.

    bench/peers/peers_bench.py [--exe build/src/app/deltacast] [--sections render,shading,frames,composite]
        [--sizes 64,128,192,256] [--modes iso,dvr] [--threads 1,2] [--frames 10] [--rounds 3]
"""
import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
VENV = os.path.join(HERE, ".venv")
PIP_PACKAGES = ["vtk==9.7.2", "numpy==2.4.6", "OpenEXR==3.5.5"]

IMAGE = 256
ORBIT_DEG = 5.0
STEP_VOXELS = 0.5
POINTS = [((0.3, 0.3, 0.3), 1.0, 0.08), ((0.7, 0.6, 0.4), 1.0, 0.08), ((0.5, 0.7, 0.7), 1.0, 0.08)]
SEGMENTS = [((0.2, 0.8, 0.2), (0.8, 0.2, 0.8), 1.0, 0.04),
            ((0.2, 0.2, 0.8), (0.8, 0.8, 0.8), 0.8, 0.03)]
DVR_COLOURS = [(0.2, (0.23, 0.30, 0.75)), (0.6, (0.87, 0.87, 0.87)), (1.0, (0.71, 0.02, 0.15))]
DVR_OPACITY = [(0.2, 0.0), (1.0, 1.0)]
OPACITY_UNIT = 0.1
ISO_VALUE = 0.5
ISO_COLOUR = (1.0, 0.8, 0.5)
ISO_LIGHT = {"ambient": 0.2, "diffuse": 0.7, "specular": 0.3, "power": 20.0}
FOCAL = (0.5, 0.5, 0.5)


# --- set-up: packages and the venv ----------------------------------------------------------

def ensure_debian(packages):
    missing = [p for p in packages
               if subprocess.run(["dpkg-query", "-W", "-f=${Status}", p], capture_output=True,
                                 text=True).stdout.find("install ok installed") < 0]
    if not missing:
        return
    print(f"# installing {' '.join(missing)} (Debian)", flush=True)
    sudo = [] if os.geteuid() == 0 else ["sudo"]
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    flags = ["-o", "DPkg::Lock::Timeout=600"]
    subprocess.run(sudo + ["apt-get", *flags, "update", "-qq"], check=True, env=env)
    subprocess.run(sudo + ["apt-get", *flags, "install", "-y", "-qq", "--no-install-recommends",
                           *missing], check=True, env=env)


def ensure_venv():
    """Re-runs this script inside bench/peers/.venv, making it on the first run."""
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV):
        return
    ensure_debian(["libosmesa6"])
    if subprocess.run([sys.executable, "-c", "import ensurepip"]).returncode != 0:
        ensure_debian(["python3-venv"])  # Debian's python3 makes venvs only with it
    python = os.path.join(VENV, "bin", "python")
    stamp = os.path.join(VENV, "peers-packages.txt")
    wanted = "\n".join(PIP_PACKAGES) + "\n"
    if not os.path.exists(python):
        print(f"# making {os.path.relpath(VENV, ROOT)}", flush=True)
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    if not os.path.exists(stamp) or open(stamp).read() != wanted:
        print(f"# pip install {' '.join(PIP_PACKAGES)}", flush=True)
        subprocess.run([python, "-m", "pip", "install", "-q", *PIP_PACKAGES], check=True)
        with open(stamp, "w") as f:
            f.write(wanted)
    os.execv(python, [python, os.path.abspath(__file__), *sys.argv[1:]])


# --- the scene ---------------------------------------------------------------------------------

def scene_volume(n):
    """The issue's field at the voxel centres, float32, x fastest (array index [z, y, x])."""
    import numpy as np
    c = (np.arange(n, dtype=np.float64) + 0.5) / n
    out = np.empty((n, n, n), dtype=np.float32)
    x = c[None, None, :]
    y = c[None, :, None]
    for k in range(n):  # a slab at a time keeps the float64 temporaries small
        z = c[k]
        v = np.zeros((n, n), dtype=np.float64)
        for (px, py, pz), a, s in POINTS:
            d2 = (x[0] - px) ** 2 + (y[0] - py) ** 2 + (z - pz) ** 2
            v += a * np.exp(-d2 / (2 * s * s))
        for (ax, ay, az), (bx, by, bz), a, s in SEGMENTS:
            dx, dy, dz = bx - ax, by - ay, bz - az
            qx, qy, qz = x[0] - ax, y[0] - ay, z - az
            t = np.clip((qx * dx + qy * dy + qz * dz) / (dx * dx + dy * dy + dz * dz), 0.0, 1.0)
            d2 = (qx - t * dx) ** 2 + (qy - t * dy) ** 2 + (qz - t * dz) ** 2
            v += a * np.exp(-d2 / (2 * s * s))
        out[k] = v
    return out


def eye_of_frame(frame):
    """The eye of frame `frame`: the start turned frame * 5 deg about +z through the focal point."""
    dist = (math.sqrt(3.0) / 2.0) / math.sin(math.radians(15.0))
    d = (1.0, 0.8, 0.6)
    length = math.sqrt(sum(v * v for v in d))
    ex, ey, ez = (dist * v / length for v in d)
    a = math.radians(ORBIT_DEG * frame)
    return (FOCAL[0] + ex * math.cos(a) - ey * math.sin(a),
            FOCAL[1] + ex * math.sin(a) + ey * math.cos(a), FOCAL[2] + ez)


def write_scene_files(workdir, n):
    path = os.path.join(workdir, f"scene_{n}.raw")
    if not os.path.exists(path):
        scene_volume(n).tofile(path)
    tf = os.path.join(workdir, "scene_dvr.tf")
    if not os.path.exists(tf):
        with open(tf, "w") as f:
            f.write("# the side-by-side scene's dvr transfer function\n")
            f.write(f"unit {OPACITY_UNIT}\n")
            for value, rgb in DVR_COLOURS:
                opacity = opacity_at(value)
                f.write(f"{value:.2f} {rgb[0]:.2f} {rgb[1]:.2f} {rgb[2]:.2f} {opacity:.3f}\n")
    return path, tf


def opacity_at(value):
    (v0, o0), (v1, o1) = DVR_OPACITY
    if value <= v0:
        return o0
    if value >= v1:
        return o1
    return o0 + (o1 - o0) * (value - v0) / (v1 - v0)


# --- deltacast ---------------------------------------------------------------------------------

def deltacast_args(raw, tf, n, mode):
    e = eye_of_frame(0)
    args = ["--volume", raw, "--dims", f"{n},{n},{n}", "--type", "float32",
            "--spacing", repr(1.0 / n), "--image", f"{IMAGE}x{IMAGE}",
            "--eye", ",".join(f"{v:.9g}" for v in e), "--look-at", "0.5,0.5,0.5", "--up", "0,0,1",
            "--fovy", "30", "--step", str(STEP_VOXELS), "--mode", mode]
    if mode == "dvr":
        args += ["--tf", tf]
    else:
        args += ["--iso", str(ISO_VALUE), "--surface-colour", ",".join(map(str, ISO_COLOUR)),
                 "--ambient", str(ISO_LIGHT["ambient"]), "--diffuse", str(ISO_LIGHT["diffuse"]),
                 "--specular", str(ISO_LIGHT["specular"]), "--shininess", str(ISO_LIGHT["power"])]
    return args


def mpi_env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                OMPI_MCA_rmaps_base_oversubscribe="1")


def run_deltacast(exe, args, ranks=1, extra_mpirun=()):
    """Runs deltacast with a report; returns the report's frames."""
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "r.json")
        cmd = [exe, *args, "--report", report, "--quiet"]
        if ranks > 1 or extra_mpirun:
            cmd = ["mpirun", "--oversubscribe", *extra_mpirun, "-np", str(ranks)] + cmd
        done = subprocess.run(cmd, env=mpi_env(), capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"deltacast failed ({done.returncode}): {' '.join(cmd)}\n{done.stderr}")
        with open(report) as f:
            return json.load(f)["frames"]


def deltacast_frame_ms(exe, raw, tf, n, mode, threads, frames, ranks=1, extra=()):
    """Means over frames 2..K+1, ms: the frame's wall time; its render phase (wall, max over
    ranks); and redistribution + composite + gather (wall, each phase's min and max over ranks
    summed). The first frame builds the octree and warms the caches."""
    args = deltacast_args(raw, tf, n, mode) + ["--frames", str(frames + 1), "--orbit",
                                               str(ORBIT_DEG), "--threads", str(threads),
                                               "--no-output", *extra]
    binding = ("--bind-to", "none") if threads > 1 and ranks > 1 else ()
    timed = run_deltacast(exe, args, ranks, binding)[1:]

    def mean_ms(value):
        return 1e3 * sum(value(f) for f in timed) / len(timed)

    def phases(stat):
        return lambda f: sum(f["phases"][p]["wall_s"][stat]
                             for p in ("redistribute", "composite", "gather"))

    return {"frame": mean_ms(lambda f: f["frame_wall_s"]),
            "render": mean_ms(lambda f: f["phases"]["render"]["wall_s"]["max"]),
            "comp_min": mean_ms(phases("min")), "comp_max": mean_ms(phases("max"))}


def deltacast_image(exe, raw, tf, n, mode, out_exr):
    args = deltacast_args(raw, tf, n, mode) + ["--output", out_exr, "--exr-type", "float",
                                               "--overwrite"]
    run_deltacast(exe, args)
    import numpy as np
    import OpenEXR
    with OpenEXR.File(out_exr) as f:
        rgba = np.asarray(f.channels()["RGBA"].pixels, dtype=np.float32)
    # Premultiplied over black: the colour channels as they are.
    return np.clip(rgba[..., :3], 0.0, 1.0)


# --- VTK ---------------------------------------------------------------------------------------

class VtkScene:
    """One render window, renderer and fixed-point mapper, kept across frames and rounds."""

    def __init__(self, volume, n, mode, threads):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")
        import vtk
        from vtk.util import numpy_support
        self.vtk = vtk
        image = vtk.vtkImageData()
        image.SetDimensions(n, n, n)
        image.SetSpacing(1.0 / n, 1.0 / n, 1.0 / n)
        image.SetOrigin(0.5 / n, 0.5 / n, 0.5 / n)
        scalars = numpy_support.numpy_to_vtk(volume.reshape(-1), deep=True)
        scalars.SetName("value")
        image.GetPointData().SetScalars(scalars)
        self.data = image

        mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        mapper.SetInputData(image)
        mapper.SetNumberOfThreads(threads)
        mapper.AutoAdjustSampleDistancesOff()
        mapper.LockSampleDistanceToInputSpacingOff()
        mapper.SetSampleDistance(STEP_VOXELS / n)
        mapper.SetInteractiveSampleDistance(STEP_VOXELS / n)
        mapper.SetImageSampleDistance(1.0)

        prop = vtk.vtkVolumeProperty()
        prop.SetInterpolationTypeToLinear()
        colour = vtk.vtkColorTransferFunction()
        opacity = vtk.vtkPiecewiseFunction()
        if mode == "dvr":
            for value, rgb in DVR_COLOURS:
                colour.AddRGBPoint(value, *rgb)
            opacity.AddPoint(0.0, 0.0)
            for value, o in DVR_OPACITY:
                opacity.AddPoint(value, o)
            prop.ShadeOff()
            prop.SetScalarOpacityUnitDistance(OPACITY_UNIT)
        else:
            colour.AddRGBPoint(0.0, *ISO_COLOUR)
            colour.AddRGBPoint(2.0, *ISO_COLOUR)
            opacity.AddPoint(0.0, 0.0)
            opacity.AddPoint(math.nextafter(ISO_VALUE, 0.0), 0.0)
            opacity.AddPoint(ISO_VALUE, 1.0)
            opacity.AddPoint(2.0, 1.0)
            prop.ShadeOn()
            prop.SetAmbient(ISO_LIGHT["ambient"])
            prop.SetDiffuse(ISO_LIGHT["diffuse"])
            prop.SetSpecular(ISO_LIGHT["specular"])
            prop.SetSpecularPower(ISO_LIGHT["power"])
        colour.ClampingOn()
        opacity.ClampingOn()
        prop.SetColor(colour)
        prop.SetScalarOpacity(opacity)

        volume_actor = vtk.vtkVolume()
        volume_actor.SetMapper(mapper)
        volume_actor.SetProperty(prop)

        renderer = vtk.vtkRenderer()
        renderer.SetBackground(0.0, 0.0, 0.0)
        renderer.AddVolume(volume_actor)
        renderer.AutomaticLightCreationOff()
        light = vtk.vtkLight()
        light.SetLightTypeToHeadlight()
        # vtkLight's ambient colour is black by default, which would drop the ambient term that
        # the fixed-point mapper's shading tables take from the light.
        light.SetAmbientColor(1.0, 1.0, 1.0)
        renderer.AddLight(light)
        window = vtk.vtkRenderWindow()
        window.SetOffScreenRendering(1)
        window.SetSize(IMAGE, IMAGE)
        window.SetMultiSamples(0)
        window.AddRenderer(renderer)
        self.renderer, self.window, self.mapper = renderer, window, mapper
        camera = renderer.GetActiveCamera()
        camera.SetFocalPoint(*FOCAL)
        camera.SetViewUp(0.0, 0.0, 1.0)
        camera.SetViewAngle(30.0)
        self.camera = camera
        self.render(0)  # builds the mapper's tables and the gradient normals once

    def render(self, frame):
        self.camera.SetPosition(*eye_of_frame(frame))
        self.camera.SetViewUp(0.0, 0.0, 1.0)
        self.renderer.ResetCameraClippingRange()
        self.window.Render()

    def frame_ms(self, frames):
        start = time.perf_counter()
        for f in range(1, frames + 1):
            self.render(f)
        return 1e3 * (time.perf_counter() - start) / frames

    def image(self):
        import numpy as np
        from vtk.util import numpy_support
        self.render(0)
        grab = self.vtk.vtkWindowToImageFilter()
        grab.SetInput(self.window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        out = grab.GetOutput()
        w, h, _ = out.GetDimensions()
        rgb = numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, 3)
        return rgb[::-1].astype(np.float32) / 255.0  # VTK's rows run bottom-up


def write_png(path, rgb):
    """rgb: float [0,1] array (rows top-down) written as 8-bit PNG with VTK's writer."""
    import numpy as np
    import vtk
    from vtk.util import numpy_support
    h, w, _ = rgb.shape
    data = np.ascontiguousarray((np.clip(rgb, 0, 1) * 255.0 + 0.5).astype(np.uint8)[::-1])
    image = vtk.vtkImageData()
    image.SetDimensions(w, h, 1)
    arr = numpy_support.numpy_to_vtk(data.reshape(-1, 3), deep=True)
    image.GetPointData().SetScalars(arr)
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()


def side_by_side(path, vtk_rgb, dc_rgb):
    """VTK | deltacast | |difference| x 4, both shown as linear values over black."""
    import numpy as np
    diff = np.clip(np.abs(vtk_rgb - dc_rgb) * 4.0, 0.0, 1.0)
    gap = np.ones((vtk_rgb.shape[0], 4, 3), dtype=np.float32)
    write_png(path, np.concatenate([vtk_rgb, gap, dc_rgb, gap, diff], axis=1))
    d = np.abs(vtk_rgb - dc_rgb).max(axis=2)
    covered_vtk = vtk_rgb.max(axis=2) > 2.0 / 255.0
    covered_dc = dc_rgb.max(axis=2) > 2.0 / 255.0
    return {"mean_abs_diff": float(d.mean()), "p99_abs_diff": float(np.percentile(d, 99)),
            "px_over_0.1": int((d > 0.1).sum()), "covered_vtk": int(covered_vtk.sum()),
            "covered_deltacast": int(covered_dc.sum()),
            "covered_only_one": int((covered_vtk ^ covered_dc).sum())}


# --- sections ----------------------------------------------------------------------------------

def load_line():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def section_render(a, workdir):
    import numpy as np
    print(f"# render: one rank, {IMAGE}x{IMAGE}, step {STEP_VOXELS} voxel, {a.frames} frames "
          f"orbiting {ORBIT_DEG:g} deg per round, best of {a.rounds} rounds (VTK then deltacast, "
          f"alternating); load {load_line()}")
    print("# vtk_ms: vtkRenderWindow::Render() per frame (fixed-point ray cast + drawing); "
          "dc_frame_ms: deltacast's whole frame; dc_render_ms: its render phase")
    print(f"{'size':>4} {'mode':>4} {'thr':>3} {'vtk_ms':>8} {'dc_frame_ms':>11} "
          f"{'dc_render_ms':>12} {'ratio':>6}")
    sizes = [int(s) for s in a.sizes.split(",")]
    image_size = min(sizes, key=lambda s: abs(s - 192))
    rows = []
    for n in sizes:
        volume = scene_volume(n)
        raw, tf = write_scene_files(workdir, n)
        for mode in a.modes.split(","):
            for threads in [int(t) for t in a.threads.split(",")]:
                os.environ["LP_NUM_THREADS"] = str(threads)
                scene = VtkScene(volume, n, mode, threads)
                vtk_best = dc_best = dc_render_best = math.inf
                for _ in range(a.rounds):
                    vtk_best = min(vtk_best, scene.frame_ms(a.frames))
                    dc = deltacast_frame_ms(a.exe, raw, tf, n, mode, threads, a.frames)
                    dc_best = min(dc_best, dc["frame"])
                    dc_render_best = min(dc_render_best, dc["render"])
                ratio = dc_best / vtk_best
                rows.append({"size": n, "mode": mode, "threads": threads, "vtk_ms": vtk_best,
                             "dc_frame_ms": dc_best, "dc_render_ms": dc_render_best,
                             "ratio": ratio})
                print(f"{n:>4} {mode:>4} {threads:>3} {vtk_best:>8.2f} {dc_best:>11.2f} "
                      f"{dc_render_best:>12.2f} {ratio:>6.3f}", flush=True)
                if n == image_size and threads == 1:
                    vtk_rgb = scene.image()
                    dc_rgb = deltacast_image(a.exe, raw, tf, n, mode,
                                             os.path.join(workdir, f"dc_{mode}.exr"))
                    png = os.path.join(a.images, f"peers_{mode}_{n}.png")
                    stats = side_by_side(png, vtk_rgb, dc_rgb)
                    print(f"#   {os.path.relpath(png, ROOT)} (VTK | deltacast | |diff| x4): "
                          + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                      for k, v in stats.items()), flush=True)
                del scene
        del volume
    by = {(r["size"], r["mode"], r["threads"]): r for r in rows}
    for n in sizes:
        for mode in a.modes.split(","):
            one, two = by.get((n, mode, 1)), by.get((n, mode, 2))
            if one and two:
                print(f"# {n}^3 {mode}: 2 threads {one['dc_render_ms'] / two['dc_render_ms']:.2f}x "
                      f"one thread (render phase), {one['dc_frame_ms'] / two['dc_frame_ms']:.2f}x "
                      f"(frame); VTK {one['vtk_ms'] / two['vtk_ms']:.2f}x")
    return rows


PVBATCH_SCRIPT = os.path.join(HERE, "pv_frames.py")


class Xvfb:
    """An X server of this run's own for pvbatch (-ac: the ranks mpirun starts need no cookie),
    on the first display number without a lock file; stopped on exit."""

    def __init__(self):
        self.proc = None
        self.display = None

    def start(self):
        if self.proc is not None:
            return self.display
        for number in range(140, 200):
            if os.path.exists(f"/tmp/.X{number}-lock"):
                continue
            proc = subprocess.Popen(["Xvfb", f":{number}", "-ac", "-noreset", "-nolisten", "tcp", "-screen",
                                     "0", "640x480x24"], stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
            socket = f"/tmp/.X11-unix/X{number}"
            for _ in range(100):
                if os.path.exists(socket) or proc.poll() is not None:
                    break
                time.sleep(0.05)
            if proc.poll() is None and os.path.exists(socket):
                self.proc, self.display = proc, f":{number}"
                return self.display
            proc.kill()
            proc.wait()
        sys.exit("could not start Xvfb on any display from :140 to :199")

    def stop(self):
        if self.proc is not None:
            self.proc.terminate()
            self.proc.wait()
            self.proc = None


XVFB = Xvfb()


def run_pvbatch(ranks, raw, n, mode, frames, attempts=3, timeout_s=120):
    """pvbatch's frame time (rank 0's view of the collective Render()), ms, and IceT's own
    per-frame composite and collect times from the ranks' timer logs (pv_frames.py). A run that
    fails is tried again (at most `attempts` in all), the failure shown."""
    env = dict(mpi_env(), DISPLAY=XVFB.start())
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), "pvbatch", PVBATCH_SCRIPT, "--raw", raw,
           "--size", str(n), "--mode", mode, "--frames", str(frames), "--image", str(IMAGE)]
    for attempt in range(1, attempts + 1):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "pv.json")
            # A session of its own, so that a run which hangs (a rank without its render
            # window waits in a barrier) can be ended whole, mpirun and its ranks.
            proc = subprocess.Popen(cmd + ["--out", out], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, start_new_session=True)
            try:
                _, err = proc.communicate(timeout=timeout_s)
                status = str(proc.returncode)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                _, err = proc.communicate()
                status = f"no answer in {timeout_s} s"
            if proc.returncode == 0 and os.path.exists(out):
                with open(out) as f:
                    return json.load(f)
        lines = [line for line in err.splitlines() if "ERR|" in line or "Error" in line]
        print(f"#   pvbatch failed ({status}, try {attempt} of {attempts}): "
              f"{(lines or ['no error line'])[0][:200]}", flush=True)
    sys.exit(f"pvbatch failed {attempts} times: {' '.join(cmd)}\n{err[-3000:]}")


def pvbatch_missing():
    for tool in ("pvbatch", "Xvfb", "mpirun"):
        if shutil.which(tool) is None:
            return tool
    return None


def section_frames(a, workdir):
    missing = pvbatch_missing()
    if missing:
        print(f"# frames: skipped, {missing} not found (Debian: paraview, xvfb; "
              f"or give --install-paraview)")
        return []
    n = a.pv_size
    raw, tf = write_scene_files(workdir, n)
    print(f"# frames: {n}^3, {IMAGE}x{IMAGE}, {a.frames} frames orbiting, best of {a.rounds} "
          f"rounds (pvbatch then deltacast, alternating); load {load_line()}")
    print("# pv_ms: pvbatch Render() per frame on rank 0 (volume representation, 'Ray Cast Only' "
          "= vtkFixedPointVolumeRayCastMapper per rank, IceT compositing); dc_frame_ms: "
          "deltacast's whole frame (render + redistribution + composite + gather, no output)")
    print(f"{'ranks':>5} {'mode':>4} {'pv_ms':>8} {'dc_frame_ms':>11} {'ratio':>6}")
    rows = []
    for mode in a.modes.split(","):
        for ranks in [int(r) for r in a.pv_ranks.split(",")]:
            pv_best = dc_best = math.inf
            for _ in range(a.rounds):
                pv = run_pvbatch(ranks, raw, n, mode, a.frames)
                pv_best = min(pv_best, pv["frame_ms"])
                dc = deltacast_frame_ms(a.exe, raw, tf, n, mode, 1, a.frames, ranks)
                dc_best = min(dc_best, dc["frame"])
            rows.append({"ranks": ranks, "mode": mode, "pv_ms": pv_best, "dc_frame_ms": dc_best})
            print(f"{ranks:>5} {mode:>4} {pv_best:>8.2f} {dc_best:>11.2f} "
                  f"{dc_best / pv_best:>6.3f}", flush=True)
    return rows


def section_composite(a, workdir):
    missing = pvbatch_missing()
    if missing:
        print(f"# composite: skipped, {missing} not found (Debian: paraview, xvfb)")
        return []
    n = a.pv_size
    raw, tf = write_scene_files(workdir, n)
    # Each scheme dense and with active-pixel runs (--sparse on, as IceT sends its images).
    schemes = {f"{c}{'+sparse' if sparse == 'on' else ''}": ("--composite", c, "--sparse", sparse)
               for c in ("direct", "binary-swap", "radix-k") for sparse in ("off", "on")}
    print(f"# composite: {n}^3 dvr, {IMAGE}x{IMAGE}, {a.frames} frames, best of {a.rounds} rounds; "
          f"load {load_line()}")
    print("# IceT: ICET_COMPOSITE_TIME + ICET_COLLECT_TIME per frame from pvbatch's timer logs; "
          "deltacast: redistribution + composite + gather phases (wall); each as min/max over the "
          "ranks (the max includes waiting for the slowest rank's render), mean over frames, ms")
    head = f"{'ranks':>5} {'icet_min':>9} {'icet_max':>9}"
    head += "".join(f" {s + '_min':>22} {s + '_max':>22}" for s in schemes)
    print(head)
    rows = []
    for ranks in [int(r) for r in a.composite_ranks.split(",")]:
        best = {}
        for _ in range(a.rounds):
            pv = run_pvbatch(ranks, raw, n, "dvr", a.frames)
            for key in ("icet_min_ms", "icet_max_ms"):
                best[key] = min(best.get(key, math.inf), pv.get(key, math.nan))
            for s, extra in schemes.items():
                dc = deltacast_frame_ms(a.exe, raw, tf, n, "dvr", 1, a.frames, ranks, extra)
                for stat in ("min", "max"):
                    key = f"{s}_{stat}"
                    best[key] = min(best.get(key, math.inf), dc[f"comp_{stat}"])
        rows.append({"ranks": ranks, **best})
        line = f"{ranks:>5} {best['icet_min_ms']:>9.3f} {best['icet_max_ms']:>9.3f}"
        line += "".join(f" {best[s + '_min']:>22.3f} {best[s + '_max']:>22.3f}" for s in schemes)
        print(line, flush=True)
    return rows


def section_shading(a, workdir):
    """Shaded dvr (--shade on: gradient lighting of every sample with opacity) against unshaded
    dvr, deltacast alone, alternating within each round; the render phase's ratio."""
    sizes = [int(s) for s in a.sizes.split(",")]
    print(f"# shading: dvr, one rank, {IMAGE}x{IMAGE}, {a.frames} frames orbiting, best of "
          f"{a.rounds} rounds (--shade off then on, alternating); load {load_line()}")
    print(f"{'size':>4} {'thr':>3} {'off_render_ms':>13} {'on_render_ms':>12} {'on/off':>6}")
    rows = []
    for n in sizes:
        raw, tf = write_scene_files(workdir, n)
        for threads in [int(t) for t in a.threads.split(",")]:
            best = {"off": math.inf, "on": math.inf}
            for _ in range(a.rounds):
                for shade in ("off", "on"):
                    dc = deltacast_frame_ms(a.exe, raw, tf, n, "dvr", threads, a.frames,
                                            extra=("--shade", shade))
                    best[shade] = min(best[shade], dc["render"])
            rows.append({"size": n, "threads": threads, **best})
            print(f"{n:>4} {threads:>3} {best['off']:>13.2f} {best['on']:>12.2f} "
                  f"{best['on'] / best['off']:>6.2f}", flush=True)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--exe", default=os.path.join(ROOT, "build", "src", "app", "deltacast"))
    p.add_argument("--sections", default="render,shading,frames,composite",
                   help="comma list of render, shading, frames, composite")
    p.add_argument("--sizes", default="64,128,192,256")
    p.add_argument("--modes", default="iso,dvr")
    p.add_argument("--threads", default="1,2")
    p.add_argument("--frames", type=int, default=10, help="timed frames per round")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--pv-size", type=int, default=192)
    p.add_argument("--pv-ranks", default="1,2")
    p.add_argument("--composite-ranks", default="2,4")
    p.add_argument("--images", default=HERE, help="folder for the side-by-side PNGs")
    p.add_argument("--install-paraview", action="store_true",
                   help="install Debian's paraview and xvfb when missing")
    a = p.parse_args()
    sections = a.sections.split(",")
    unknown = [s for s in sections if s not in ("render", "shading", "frames", "composite")]
    if unknown:
        sys.exit(f"--sections: {unknown[0]!r} is not a section (accepted: render, shading, "
                 f"frames, composite)")
    if not os.access(a.exe, os.X_OK):
        sys.exit(f"{a.exe} is not an executable: build the deltacast target or give --exe")
    if a.install_paraview:
        ensure_debian(["paraview", "python3-paraview", "xvfb", "xauth"])
    ensure_venv()
    a.exe = os.path.abspath(a.exe)
    print(f"# {os.uname().machine}, {os.cpu_count()} cores; deltacast {a.exe}")
    workdir = os.path.join(ROOT, "build", "peers")
    os.makedirs(workdir, exist_ok=True)
    os.makedirs(a.images, exist_ok=True)
    try:
        if "render" in sections:
            section_render(a, workdir)
        if "shading" in sections:
            section_shading(a, workdir)
        if "frames" in sections:
            section_frames(a, workdir)
        if "composite" in sections:
            section_composite(a, workdir)
    finally:
        XVFB.stop()


if __name__ == "__main__":
    main()
