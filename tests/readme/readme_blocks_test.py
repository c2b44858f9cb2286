#!/usr/bin/env python3
"""Runs every shell block of README.md as pasted, so that the README cannot go stale.

The files git tracks or would track (not the ignored ones) are copied into a new temporary folder (what a fresh clone
holds) and each ```sh block runs there with bash -e -o pipefail, in the README's order (later
blocks use what earlier ones made), as the user who runs the test and with no OMPI_* variables:
a block that forgets what mpirun needs as root or on fewer cores than ranks fails here.

What is changed, and why:
- `--frames N` becomes `--frames 2` (at most), to keep the test short; everything else of each
  command line is run as written.
- build/ in the copy is a link to the build under test (what scripts/setup.sh would have made),
  so that nothing is compiled again, and HOME is a new empty folder (a block that installs into
  ~/.local installs there).
- Top-level set-up and test commands are not run: scripts/setup.sh (CI runs it through
  scripts/test.sh, and it installs packages) is replaced in the copy by a script that does
  nothing, and lines that call scripts/test.sh or scripts/fuzz.sh (the test command itself, which
  CI runs) are skipped. Every other line runs, scripts/demo.sh included.
Without --smpi (SimGrid missing) lines calling scripts/delta.sh are skipped and said so.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

MAX_FRAMES = 2
SKIPPED = re.compile(r"^\s*(scripts/test\.sh|scripts/fuzz\.sh)\b")


def shell_blocks(readme_text):
    """(line number, text) of every ```sh or ```bash block."""
    blocks, current, start = [], None, 0
    for number, line in enumerate(readme_text.splitlines(), 1):
        if current is None:
            if re.match(r"^```(sh|bash)\s*$", line):
                current, start = [], number + 1
        elif line.startswith("```"):
            blocks.append((start, "\n".join(current) + "\n"))
            current = None
        else:
            current.append(line)
    if current is not None:
        sys.exit(f"README.md: the block from line {start} is never closed")
    return blocks


def command_lines(block):
    """The block's commands, continuation lines joined."""
    commands, pending = [], ""
    for line in block.splitlines():
        pending += line
        if pending.endswith("\\"):
            pending = pending[:-1] + " "
            continue
        if pending.strip():
            commands.append(pending)
        pending = ""
    return commands


def cap_frames(command):
    return re.sub(r"--frames\s+(\d+)",
                  lambda m: f"--frames {min(int(m.group(1)), MAX_FRAMES)}", command)


def copy_tree(source, destination):
    listed = subprocess.run(["git", "-C", source, "ls-files", "-z", "--cached", "--others", "--exclude-standard"], capture_output=True, check=True)
    for name in listed.stdout.decode().split("\0"):
        if not name or not os.path.lexists(os.path.join(source, name)):
            continue  # deleted in the working tree
        target = os.path.join(destination, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copy2(os.path.join(source, name), target, follow_symlinks=False)
    stub = os.path.join(destination, "scripts", "setup.sh")
    with open(stub, "w") as f:
        f.write("#!/bin/sh\n# replaced by tests/readme/readme_blocks_test.py: CI runs set-up\nexit 0\n")
    os.chmod(stub, 0o755)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--source", required=True)
    parser.add_argument("--build", required=True)
    parser.add_argument("--smpi", action="store_true", help="the build has the SMPI variant")
    args = parser.parse_args()

    with open(os.path.join(args.source, "README.md")) as f:
        blocks = shell_blocks(f.read())
    if not blocks:
        sys.exit("README.md has no shell blocks")

    env = {k: v for k, v in os.environ.items()
           if not k.startswith("OMPI_") and not k.startswith("DELTACAST_")}

    failures, ran = [], 0
    with tempfile.TemporaryDirectory(prefix="deltacast-readme.") as work:
        tree = os.path.join(work, "tree")
        env["HOME"] = os.path.join(work, "home")
        os.makedirs(env["HOME"])
        copy_tree(args.source, tree)
        os.symlink(os.path.abspath(args.build), os.path.join(tree, "build"))
        for start, block in blocks:
            lines = []
            for command in command_lines(block):
                if SKIPPED.match(command) or (not args.smpi and "scripts/delta.sh" in command):
                    print(f"README.md:{start}: skipped: {command.strip()}")
                    continue
                lines.append(cap_frames(command))
            if not lines:
                continue
            script = "\n".join(lines) + "\n"
            began = time.monotonic()
            run = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=tree, env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            ran += 1
            verdict = "ok" if run.returncode == 0 else f"FAILED (exit {run.returncode})"
            print(f"README.md:{start}: {verdict} in {time.monotonic() - began:.1f} s")
            if run.returncode != 0:
                print("  " + script.replace("\n", "\n  "))
                print(run.stdout[-4000:])
                failures.append(start)
    print(f"{ran} blocks run, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
