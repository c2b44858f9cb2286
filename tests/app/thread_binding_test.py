#!/usr/bin/env python3
"""--threads under mpirun: a rank bound to one core (Open MPI's default) gets one warning line from
rank 0 and the run still succeeds; unbound, with CPUs enough, no warning.

Usage: thread_binding_test.py --exe DELTACAST -- MPIEXEC [mpiexec flags...]
"""

import argparse
import os
import subprocess
import sys

WARNING = "deltacast: warning: --threads"


def run(cmd):
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=120)
    if done.returncode != 0:
        sys.exit(f"FAIL: exit {done.returncode}: {' '.join(cmd)}\n{done.stderr}")
    return [line for line in done.stderr.splitlines() if WARNING in line]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--exe", required=True)
    p.add_argument("mpiexec", nargs="+")
    a = p.parse_args()
    base = [a.exe, "--volume", "gaussian:16", "--image", "32x32", "--frames", "1", "--no-output",
            "--quiet", "--threads", "2"]
    bound = run(a.mpiexec + ["-n", "1", "--bind-to", "core"] + base)
    if len(bound) != 1 or "--bind-to none" not in bound[0]:
        sys.exit(f"FAIL: a rank bound to one core should get one warning naming --bind-to none, "
                 f"got {bound}")
    print("bound to a core: one warning:", bound[0])
    unbound = run(a.mpiexec + ["-n", "1", "--bind-to", "none"] + base)
    if len(os.sched_getaffinity(0)) >= 2:
        if unbound:
            sys.exit(f"FAIL: unbound on {len(os.sched_getaffinity(0))} CPUs, got {unbound}")
        print("unbound: no warning")
    else:
        print("unbound: one CPU here, the warning is expected:", unbound)
    print("PASS")


if __name__ == "__main__":
    main()
