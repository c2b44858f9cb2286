#!/usr/bin/env python3
"""deltacast on the simulated Delta (scripts/delta.sh, SimGrid SMPI) at N ranks:

- a rendered frame priced by the i860 node model, twice: the report says its network time is
  simulated, every phase has a simulated time, the render phase's is exactly the node model's
  charge, the routed model's prediction is beside it, the frame is written, and the two reports
  are identical in everything SimGrid decides (simulated times, bytes, predictions), and the
  frame is bit for bit the one the plain MPI build renders at N ranks (the simulated exchange
  sends its messages one at a time, the plain one all at once: the same pixels must arrive);
- the Sec. 5 test program twice, identical again, and slower channels make the simulated
  exchange slower, so the comparisons can fail;
- --threads 2 is refused in one line, with a non-zero exit.

Usage: smpi_run_test.py --delta scripts/delta.sh -np N --exe DELTACAST --compare EXR_COMPARE
                         -- MPIEXEC -n N [flags...]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

BASE = ["--volume", "gaussian:32", "--image", "64x64", "--region", "8", "--quiet"]

# Figures that come from the host (CPU time, memory) rather than from the simulation.
HOST_KEYS = {"cpu_s", "peak_rss_bytes", "peak_rss_bytes_by_rank", "render_imbalance"}


def simulated_part(value):
    if isinstance(value, dict):
        return {k: simulated_part(v) for k, v in value.items() if k not in HOST_KEYS}
    if isinstance(value, list):
        return [simulated_part(v) for v in value]
    return value


def run(delta, ranks, options):
    proc = subprocess.run([delta, "-np", str(ranks)] + options, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, timeout=300)
    return proc.returncode, proc.stdout.decode(), proc.stderr.decode()


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--delta", required=True)
    parser.add_argument("-np", type=int, required=True)
    parser.add_argument("--exe", required=True, help="the plain MPI build's deltacast")
    parser.add_argument("--compare", required=True, help="exr_compare")
    parser.add_argument("mpiexec", nargs=argparse.REMAINDER)
    a = parser.parse_args()
    mpiexec = a.mpiexec[1:] if a.mpiexec[:1] == ["--"] else a.mpiexec
    failures = []
    with tempfile.TemporaryDirectory(prefix="deltacast_smpi.") as root:
        rendered = []
        for tag in ("a", "b"):
            out = os.path.join(root, "frame_%s.exr" % tag)
            report = os.path.join(root, "render_%s.json" % tag)
            code, _, err = run(a.delta, a.np, BASE + ["--node", "i860", "--output", out,
                                                       "--report", report])
            if code != 0:
                failures.append("render run failed (%d):\n%s" % (code, err))
                continue
            rendered.append(json.load(open(report)))
            frame = rendered[-1]["frames"][0]
            if frame["network_time_source"] != "simulated":
                failures.append("render run: network_time_source %s" % frame["network_time_source"])
            for phase in ("render", "redistribute", "composite", "gather"):
                if not frame["phases"][phase]["wall_s"]["max"] > 0:
                    failures.append("render run: no simulated time in %s" % phase)
            render = frame["phases"]["render"]
            if abs(render["wall_s"]["max"] - render["charged_s"]["max"]) > 1e-9:
                failures.append("render run: simulated render %g s, node model charged %g s"
                                % (render["wall_s"]["max"], render["charged_s"]["max"]))
            if not frame["delta_redistribution"]["routed_s"] > 0:
                failures.append("render run: no routed prediction beside the simulated time")
            if not os.path.getsize(out) > 0:
                failures.append("render run wrote no frame")
        if len(rendered) == 2 and simulated_part(rendered[0]) != simulated_part(rendered[1]):
            failures.append("two simulations of the same rendered frame gave different reports")
        plain = os.path.join(root, "frame_mpi.exr")
        proc = subprocess.run(mpiexec + [a.exe] + BASE + ["--output", plain],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=300)
        if proc.returncode != 0:
            failures.append("plain MPI run failed (%d):\n%s" % (proc.returncode,
                                                              proc.stderr.decode()))
        elif rendered:
            cmp = subprocess.run([a.compare, os.path.join(root, "frame_a.exr"), plain],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            if cmp.returncode != 0:
                failures.append("simulated and plain MPI frames differ: %s"
                                % cmp.stdout.decode().strip())

        reports = []
        for tag, link, node in (("a", "25", "10"), ("b", "25", "10"), ("slow", "5", "2")):
            path = os.path.join(root, "redistribution_%s.json" % tag)
            code, _, err = run(a.delta, a.np, BASE + ["--node", "i860", "--redistribution-only",
                                                       "--frames", "2",
                                                       "--orbit", "10", "--link-mbps", link,
                                                       "--node-channel-mbps", node,
                                                       "--report", path])
            if code != 0:
                failures.append("redistribution run %s failed (%d):\n%s" % (tag, code, err))
                reports.append(None)
            else:
                reports.append(json.load(open(path)))
        if all(r is not None for r in reports):
            first, second, slow = (simulated_part(r) for r in reports)
            if first != second:
                failures.append("two runs of the same simulation gave different reports")
            for f in first["frames"]:
                if f["network_time_source"] != "simulated":
                    failures.append("redistribution run: source %s" % f["network_time_source"])
            fast_s = first["frames"][0]["phases"]["redistribute"]["wall_s"]["max"]
            slow_s = slow["frames"][0]["phases"]["redistribute"]["wall_s"]["max"]
            if not slow_s > 2 * fast_s > 0:
                failures.append("5 and 2 MB/s channels: redistribution %g s, against %g s at "
                                "25 and 10" % (slow_s, fast_s))
            print("simulated redistribution %.3f ms (routed %.3f ms), %.3f ms on slower channels"
                  % (1e3 * fast_s, 1e3 * first["frames"][0]["delta_redistribution"]["routed_s"],
                     1e3 * slow_s))

        code, _, err = run(a.delta, a.np, BASE + ["--threads", "2", "--no-output"])
        lines = [l for l in err.splitlines() if l.strip()]
        if code == 0 or len(lines) != 1 or "--threads 2" not in lines[0]:
            failures.append("--threads 2 under SMPI: exit %d, stderr:\n%s" % (code, err))

    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
