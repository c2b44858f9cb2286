#!/usr/bin/env python3
"""Determinism: the same options give bit-identical EXR pixels (float32) from run to run, and the
screen-region assignment (--assign random with any --seed, interleaved, contiguous) and the
exchange method (--exchange p2p or alltoallv) change how pixels travel, never the image.
Each pair of runs is compared with exr_compare (every channel's bit pattern). One pair with a
different camera must differ, so the comparison can fail.

Usage: determinism_test.py --exe DELTACAST --compare EXR_COMPARE -- MPIEXEC -n N [flags...]
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

BASE = ["--volume", "gaussian:40", "--image", "128x96", "--region", "8", "--exr-type", "float"]
EYE = ["--eye", "1.9,1.3,2.2"]  # unless a run gives its own

# (name, options of run A, options of run B, must be identical)
PAIRS = [
    ("run_to_run", ["--assign", "random", "--seed", "1"], ["--assign", "random", "--seed", "1"],
     True),
    ("run_to_run_adaptive", ["--adaptive", "on"], ["--adaptive", "on"], True),
    ("seed_1_vs_2", ["--assign", "random", "--seed", "1"], ["--assign", "random", "--seed", "2"],
     True),
    ("seed_7_vs_123456", ["--assign", "random", "--seed", "7"],
     ["--assign", "random", "--seed", "123456"], True),
    ("interleaved_vs_contiguous", ["--assign", "interleaved"], ["--assign", "contiguous"], True),
    ("p2p_vs_alltoallv", ["--exchange", "p2p"], ["--exchange", "alltoallv"], True),
    ("random_alltoallv_vs_interleaved_p2p",
     ["--assign", "random", "--seed", "5", "--exchange", "alltoallv"],
     ["--assign", "interleaved", "--exchange", "p2p"], True),
    ("dvr_seed_3_vs_4_alltoallv", ["--mode", "dvr", "--assign", "random", "--seed", "3"],
     ["--mode", "dvr", "--assign", "random", "--seed", "4", "--exchange", "alltoallv"], True),
    ("binary_swap_run_to_run", ["--mode", "dvr", "--composite", "binary-swap"],
     ["--mode", "dvr", "--composite", "binary-swap"], True),
    ("radix_k_run_to_run", ["--mode", "dvr", "--composite", "radix-k"],
     ["--mode", "dvr", "--composite", "radix-k"], True),
    ("other_camera_differs", [], ["--eye", "2.2,1.3,1.9"], False),
]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--compare", required=True)
    parser.add_argument("launcher", nargs=argparse.REMAINDER)
    a = parser.parse_args()
    launcher = [x for x in a.launcher if x != "--"]
    root = tempfile.mkdtemp(prefix="deltacast_determinism.")
    failures = []
    try:
        for name, opts_a, opts_b, identical in PAIRS:
            paths = []
            for tag, opts in (("a", opts_a), ("b", opts_b)):
                path = os.path.join(root, "%s_%s.exr" % (name, tag))
                eye = [] if "--eye" in opts else EYE
                proc = subprocess.run(launcher + [a.exe] + BASE + eye + opts + ["--output", path],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                      timeout=300)
                if proc.returncode != 0:
                    failures.append("%s: run %s failed:\n%s" % (name, tag, proc.stdout.decode()))
                paths.append(path)
            if len(failures) and failures[-1].startswith(name + ":"):
                continue
            cmp = subprocess.run([a.compare] + paths, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT)
            verdict = cmp.stdout.decode().strip()
            print("%s: %s" % (name, verdict))
            if cmp.returncode == 2 or (cmp.returncode == 0) != identical:
                failures.append("%s: expected %s, exr_compare said: %s"
                                % (name, "identical" if identical else "a difference", verdict))
    finally:
        shutil.rmtree(root, ignore_errors=True)
    for f in failures:
        print("FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
