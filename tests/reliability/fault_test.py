#!/usr/bin/env python3
"""Faults under mpiexec: a rank that dies mid-run, a disk that fills up, a read-only folder.

1. Rank death: DELTACAST_FAULT_RANK=k DELTACAST_FAULT_AFTER=n makes rank k _Exit(9) before its
   (n+1)-th collective call. For several k and n the whole job must end within DEADLINE_S (no rank
   left waiting in a collective), exit non-zero, name rank k in its output (our line, and Open
   MPI's report of the process that exited) and leave nothing in the output folder. A run without
   the fault shows the same command succeeds and writes its files, so the checks can fail. A
   fault in the first frame leaves no file; a fault in the second leaves at most the first
   frame's file, whole: bit-identical to the run without the fault (exr_compare).
2. Full disk (root only, needs mount): a 64 KiB tmpfs, filled but for 8 KiB, holds the output
   folder. The folder is writable, so the run starts, and the EXR cannot be written: every rank
   must exit 2 (the failure agreed, the job not aborted) with one error line naming the file,
   and leave the tmpfs empty (the temporary file is removed, no partial image appears).
3. Read-only folder (root only, needs mount; as root a mode-0555 folder is still writable): the
   output folder on a read-only tmpfs must be refused before rendering, as a user error (exit 2).
Parts 2 and 3 print SKIPPED with the reason when the mount is not possible.

Usage: fault_test.py --exe DELTACAST --compare EXR_COMPARE -- MPIEXEC -n 4 [mpiexec flags...]
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

DEADLINE_S = 20
COMMAND_TIMEOUT_S = 120
ERROR_PREFIX = "deltacast: error:"
COMMON = ["--volume", "gaussian:32", "--exr-type", "float"]
BASE = COMMON + ["--image", "96x96", "--frames", "2", "--orbit", "10"]


def run(cmd, env_extra=None):
    env = dict(os.environ)
    env.update(env_extra or {})
    start = time.monotonic()
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                              timeout=COMMAND_TIMEOUT_S)
        rc, out = proc.returncode, proc.stdout.decode(errors="replace")
    except subprocess.TimeoutExpired as e:
        rc, out = None, (e.stdout or b"").decode(errors="replace")
    return rc, out, time.monotonic() - start


def leftovers(folder):
    found = []
    for dirpath, dirnames, filenames in os.walk(folder):
        found += [os.path.join(dirpath, n) for n in dirnames + filenames]
    return found


def check_rank_death(launcher, exe, compare, root, ranks):
    problems = []
    good = os.path.join(root, "good")
    os.makedirs(good)
    rc, out, secs = run(launcher + [exe] + BASE + ["--output", os.path.join(good, "f%d.exr")])
    written = sorted(os.listdir(good))
    if rc != 0 or written != ["f0.exr", "f1.exr"]:
        problems.append("the run without a fault failed (rc %s, wrote %s):\n%s" % (rc, written, out))
        return problems
    print("no fault: rc 0 in %.1f s, wrote %s" % (secs, " ".join(written)))

    # Of the 22 collective calls of this two-frame run at 4 ranks, two are the option checks in
    # main, two set up the frame loop and each frame makes eight and then agrees on its write.
    # n = 2 is the frame loop's first call, 6 lies inside the first frame's exchange, 15 inside
    # the second frame.
    for rank in sorted({0, ranks - 1, ranks // 2}):
        for after in (2, 6, 15):
            work = os.path.join(root, "rank%d_after%d" % (rank, after))
            os.makedirs(work)
            cmd = launcher + [exe] + BASE + ["--output", os.path.join(work, "f%d.exr")]
            rc, out, secs = run(cmd, {"DELTACAST_FAULT_RANK": str(rank),
                                      "DELTACAST_FAULT_AFTER": str(after)})
            name = "rank %d after %d calls" % (rank, after)
            if rc is None:
                problems.append("%s: the job hung (killed after %d s):\n%s"
                                % (name, COMMAND_TIMEOUT_S, out))
                continue
            if rc == 0:
                problems.append("%s: the job exited 0 (did the fault fire?):\n%s" % (name, out))
            if secs > DEADLINE_S:
                problems.append("%s: the job took %.1f s to end (limit %d s)"
                                % (name, secs, DEADLINE_S))
            ours = "fault injection: rank %d exits abruptly" % rank in out
            # Open MPI: "... noticed that process rank K with PID ... exited on signal" or the
            # "Process name: [[job,K],..." / "rank K" of its non-zero exit report.
            theirs = re.search(r"(process rank %d\b|\[\[\d+,\d+\],%d\]|rank %d\b.*exit)"
                               % (rank, rank, rank), out.replace(
                                   "fault injection: rank %d" % rank, "")) is not None
            if not ours:
                problems.append("%s: the dying rank's line is missing:\n%s" % (name, out))
            if not theirs:
                problems.append("%s: the launcher's output does not name rank %d:\n%s"
                                % (name, rank, out))
            left = leftovers(work)
            allowed = [] if after < 10 else [os.path.join(work, "f0.exr")]
            for path in left:
                if path not in allowed:
                    problems.append("%s: file left behind: %s" % (name, path))
                    continue
                same = subprocess.run([compare, path, os.path.join(good, os.path.basename(path))],
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
                if same.returncode != 0:
                    problems.append("%s: %s is not the whole frame: %s"
                                    % (name, path, same.stdout.decode().strip()))
            print("%s: rc %s in %.1f s, named by deltacast %s, by mpiexec %s, left %d files"
                  % (name, rc, secs, ours, theirs, len(left)))
    return problems


def mount_tmpfs(path, options):
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return "not root" if os.geteuid() != 0 else "no mount command"
    os.makedirs(path)
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", path],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if proc.returncode != 0:
        return "mount -t tmpfs -o %s failed: %s" % (options, proc.stdout.decode().strip())
    return None


def umount(path):
    subprocess.run(["umount", path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def check_full_disk(launcher, exe, root):
    disk = os.path.join(root, "full")
    why = mount_tmpfs(disk, "size=64k")
    if why:
        print("SKIPPED full disk: %s" % why)
        return []
    problems = []
    try:
        # Fill the disk but for a few pages, less than the image needs.
        filler = os.path.join(disk, "filler")
        with open(filler, "wb") as f:
            f.write(b"\0" * (56 * 1024))
        target = os.path.join(disk, "frame.exr")
        rc, out, secs = run(launcher + [exe] + COMMON + ["--image", "256x256", "--output", target])
        errors = [l for l in out.splitlines() if l.startswith(ERROR_PREFIX)]
        # The failed write is agreed on every rank, which then exits through MPI_Finalize with
        # the user-error status: the job is not aborted (Open MPI's mpirun could hang in its own
        # teardown after an MPI_Abort).
        if rc != 2:
            problems.append("full disk: rc %s, expected 2:\n%s" % (rc, out))
        if "MPI_ABORT" in out:
            problems.append("full disk: the job was aborted:\n%s" % out)
        if len(errors) != 1 or target not in errors[0]:
            problems.append("full disk: expected one error line naming %s:\n%s" % (target, out))
        left = [p for p in leftovers(disk) if p != filler]
        if left:
            problems.append("full disk: files left behind: %s" % left)
        print("full disk: rc %s in %.1f s, error line: %s, left %d files"
              % (rc, secs, errors[0] if errors else None, len(left)))
    finally:
        umount(disk)
    return problems


def check_read_only(launcher, exe, root):
    folder = os.path.join(root, "ro")
    why = mount_tmpfs(folder, "ro,size=64k")
    if why:
        print("SKIPPED read-only folder: %s" % why)
        return []
    problems = []
    try:
        target = os.path.join(folder, "frame.exr")
        rc, out, secs = run(launcher + [exe] + COMMON + ["--image", "96x96", "--output", target])
        errors = [l for l in out.splitlines() if l.startswith(ERROR_PREFIX)]
        if rc != 2:
            problems.append("read-only folder: rc %s, expected 2 (a user error):\n%s" % (rc, out))
        if len(errors) != 1 or "not writable" not in errors[0] or target not in errors[0]:
            problems.append("read-only folder: expected one 'not writable' line:\n%s" % out)
        print("read-only folder: rc %s in %.1f s, error line: %s"
              % (rc, secs, errors[0] if errors else None))
    finally:
        umount(folder)
    return problems


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--compare", required=True)
    parser.add_argument("--ranks", type=int, default=4)
    parser.add_argument("launcher", nargs=argparse.REMAINDER)
    a = parser.parse_args()
    launcher = [x for x in a.launcher if x != "--"]
    root = tempfile.mkdtemp(prefix="deltacast_fault.")
    try:
        problems = check_rank_death(launcher, a.exe, a.compare, root, a.ranks)
        problems += check_full_disk(launcher, a.exe, root)
        problems += check_read_only(launcher, a.exe, root)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    for p in problems:
        print("FAILED: " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
