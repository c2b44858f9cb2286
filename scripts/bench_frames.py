#!/usr/bin/env python3
"""Whole-frame times of the real program (render + redistribution + composite + gather, wall).

Runs, for each rank count N, volume size S and mode M,

    mpirun -np N deltacast --volume gaussian:S --image 256x256 --mode M --frames 8 --orbit 5
                           --no-output --report R.json

and prints ms per frame: the mean of 'frame_wall_s' over frames 2..8 (the first frame builds the
octree and warms caches) beside the mean over the same frames of the render phase's CPU time, max
over ranks (with --threads, the render threads' CPU time included, and mpirun told not to bind
the ranks to one core each). It only runs the built binary.

    scripts/bench_frames.py [--exe BUILD/src/app/deltacast] [--ranks 1,2,4,8] [--sizes 128,192]
                            [--modes iso,dvr] [--frames 8] [-- extra deltacast options]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def run(exe, n, size, mode, frames, extra):
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "r.json")
        # Open MPI binds each rank to one core; render threads need the rank unbound.
        binding = ["--bind-to", "none"] if any(x.startswith("--threads") for x in extra) else []
        cmd = ["mpirun", "--oversubscribe", *binding, "-np", str(n), exe, "--volume", f"gaussian:{size}",
               "--image", "256x256", "--mode", mode, "--frames", str(frames), "--orbit", "5",
               "--no-output", "--report", report] + extra
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        done = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
        if done.returncode != 0:
            sys.exit(f"failed ({done.returncode}): {' '.join(cmd)}\n{done.stderr}")
        with open(report) as f:
            data = json.load(f)
    timed = data["frames"][1:] or data["frames"]
    wall = sum(f["frame_wall_s"] for f in timed) / len(timed)
    render = sum(f["phases"]["render"]["cpu_s"]["max"] for f in timed) / len(timed)
    return 1e3 * wall, 1e3 * render


def main():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--exe", default=os.path.join(here, "build", "src", "app", "deltacast"))
    p.add_argument("--ranks", default="1,2,4,8")
    p.add_argument("--sizes", default="128,192")
    p.add_argument("--modes", default="iso,dvr")
    p.add_argument("--frames", type=int, default=8)
    p.add_argument("extra", nargs="*", help="options passed on to deltacast (after --)")
    a = p.parse_args()
    if not os.access(a.exe, os.X_OK):
        sys.exit(f"{a.exe} is not an executable: build the deltacast target or give --exe")
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    print(f"# {os.uname().machine}, {os.cpu_count()} cores, load {load}; 256x256, {a.frames} "
          f"frames orbiting 5 deg, mean of frames 2..{a.frames}")
    print(f"{'ranks':>5} {'size':>5} {'mode':>4} {'frame_ms':>9} {'render_cpu_max_ms':>18}")
    for size in [int(s) for s in a.sizes.split(",")]:
        for mode in a.modes.split(","):
            for n in [int(r) for r in a.ranks.split(",")]:
                wall, render = run(a.exe, n, size, mode, a.frames, a.extra)
                print(f"{n:>5} {size:>5} {mode:>4} {wall:>9.2f} {render:>18.2f}", flush=True)


if __name__ == "__main__":
    main()
