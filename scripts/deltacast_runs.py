"""Shared pieces of the experiment drivers: running deltacast under mpirun and reading its report."""

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def results_folder(out, quick: bool) -> Path:
    """Where a driver writes: --out when given, else results/, or results/quick/ (git-ignored) for
    a --quick run, so that a quick run never replaces the committed tables."""
    if out is not None:
        return out
    return ROOT / "results" / "quick" if quick else ROOT / "results"


def default_binary() -> Path:
    return ROOT / "build" / "src" / "app" / "deltacast"


def machine_line() -> str:
    cores = os.cpu_count() or 1
    return f"{platform.node()} ({platform.system()} {platform.release()}, {platform.machine()}), {cores} cores"


def mpirun_command(ranks: int) -> list:
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks)]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


def run_deltacast(binary: Path, ranks: int, args: list, timeout_s: float = 1800.0) -> dict:
    """Runs one deltacast job and returns its JSON report."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.json"
        cmd = mpirun_command(ranks) + [str(binary)] + args + ["--quiet", "--report", str(report)]
        print("  $ " + " ".join(cmd), file=sys.stderr, flush=True)
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        if done.returncode != 0:
            raise RuntimeError(f"deltacast failed ({done.returncode}): {done.stderr.strip()}")
        return json.loads(report.read_text())


def default_delta() -> Path:
    return ROOT / "scripts" / "delta.sh"


def run_simulated(delta: Path, ranks: int, args: list, timeout_s: float = 3600.0):
    """Runs one deltacast job on the simulated Delta (scripts/delta.sh, SimGrid SMPI): returns its
    JSON report and the real seconds the simulation took on this machine."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.json"
        cmd = [str(delta), "-np", str(ranks)] + args + ["--quiet", "--report", str(report)]
        print("  $ " + " ".join(cmd), file=sys.stderr, flush=True)
        start = time.monotonic()
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        real_s = time.monotonic() - start
        if done.returncode != 0:
            raise RuntimeError(f"delta.sh failed ({done.returncode}): {done.stderr.strip()}")
        return json.loads(report.read_text()), real_s


def add_run_arguments(ap) -> None:
    """The options every driver that runs both here and on the simulated Delta takes: the
    binaries, which of the two runs to skip, and the output folder."""
    ap.add_argument("--deltacast", type=Path, default=default_binary())
    ap.add_argument("--delta", type=Path, default=default_delta(),
                    help="the simulated Delta's launcher (scripts/delta.sh, which builds it once)")
    ap.add_argument("--no-simulated", action="store_true", help="skip the simulated Delta (SMPI)")
    ap.add_argument("--no-host", action="store_true", help="skip the mpirun runs on this machine")
    ap.add_argument("--out", type=Path, default=None,
                    help="folder for the table, CSV and plot (results/; results/quick/ with --quick)")


def mean(values):
    values = list(values)
    return sum(values) / len(values) if values else 0.0


def write_markdown(path: Path, title: str, header_lines: list, columns: list, rows: list,
                   notes: list = ()) -> None:
    lines = [f"# {title}", ""]
    lines += [f"- {h}" for h in header_lines]
    lines += ["", "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    if notes:
        lines += [""] + list(notes)
    path.write_text("\n".join(lines) + "\n")
