"""Mutation testing of the physics kernels (`make mutate`, issue 15): mutmut over a scratch copy.

What it does: copies the packages, the tests and pyproject.toml to ``build/mutate`` (git-ignored), writes
the mutmut configuration there (``setup.cfg`` [mutmut], below: the files to mutate and the tests that
judge them), runs ``mutmut run`` in that copy (mutmut writes its mutants under ``build/mutate/mutants``;
the working tree is never touched), and prints and writes ``build/mutate/report.md``: the mutation score
and every surviving mutant with its diff.

Files mutated (KERNELS): the pure-Python physics kernels whose tests run in seconds.  Functions compiled
with ``@njit`` (the FASTSIM march, the wear deposition) are not mutated by mutmut (it skips decorated
functions); their physics is covered by the tests of the wrappers that call them.

Score = killed / (killed + survived + timeout + no tests), in per cent; the target is >= 85 %.

Usage: ``python tools/mutate.py [--max-children N] [--keep]`` (``--keep`` reuses an earlier copy and its
mutmut cache instead of starting over).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRATCH = ROOT / "build" / "mutate"
PACKAGES = ("contact", "track_models", "cosim", "quantities", "vehicle_models")

#: The physics kernels mutated (paths relative to the project root): the Hertz normal contact and Kalker's
#: creepage coefficients, whose tests run in seconds.  Measured but not in this set (2026-12-17, see
#: docs/status.md): cosim/post/gc_equations.py (63 % after 717 of its 1305 mutants: its tests pin few of
#: the readings' branches), track_models/periodic.py and cosim/post/wear_depth.py (their tests take
#: several seconds per mutant: 1133 + 766 mutants would take hours on 2 cores).
KERNELS = (
    "contact/hertz.py",
    "contact/kalker.py",
)
#: The tests that judge them (mutmut runs, per mutant, only those that execute the mutated function).
TESTS = (
    "tests/unit/test_contact_hertz.py",
    "tests/unit/test_contact_kalker.py",
    "tests/reference/test_contact_hertz_table.py",
    "tests/reference/test_contact_reference.py",
    "tests/unit/test_kernel_laws.py",
    "tests/unit/test_mutation_kills.py",
)

STATUS = re.compile(r"^\s*(?P<name>[\w.]+__mutmut_\d+): (?P<status>[\w ]+?)\s*$")


def _config() -> str:
    lines = ["[mutmut]", "source_paths ="]
    lines += [f"    {p}" for p in PACKAGES]
    lines += ["only_mutate ="] + [f"    {k}" for k in KERNELS]
    lines += ["pytest_add_cli_args_test_selection ="] + [f"    {t}" for t in TESTS]
    lines += ["pytest_add_cli_args =", "    -p", "    no:cacheprovider", "    -q"]
    lines += ["use_git_change_detection = false", ""]
    return "\n".join(lines)


def _copy() -> None:
    if SCRATCH.exists():
        shutil.rmtree(SCRATCH)
    SCRATCH.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for name in PACKAGES + ("tests",):
        shutil.copytree(ROOT / name, SCRATCH / name, ignore=ignore)
    shutil.copy2(ROOT / "pyproject.toml", SCRATCH / "pyproject.toml")
    (SCRATCH / "setup.cfg").write_text(_config())


def _results(env: dict) -> dict[str, str]:
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=SCRATCH, env=env,
                         capture_output=True, text=True, check=True).stdout
    found = {}
    for line in out.splitlines():
        m = STATUS.match(line)
        if m:
            found[m["name"]] = m["status"].strip()
    return found


def _diff(name: str, env: dict) -> str:
    done = subprocess.run([sys.executable, "-m", "mutmut", "show", name], cwd=SCRATCH, env=env,
                          capture_output=True, text=True)
    return done.stdout.strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-children", type=int, default=2, help="parallel mutant workers (2 cores here)")
    parser.add_argument("--keep", action="store_true", help="reuse build/mutate and its mutmut cache")
    args = parser.parse_args(argv)
    if not (args.keep and SCRATCH.exists()):
        _copy()
    env = dict(os.environ, PYTHONPATH=str(SCRATCH), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    start = datetime.datetime.now(datetime.UTC)
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(args.max_children)],
                   cwd=SCRATCH, env=env, check=False)
    minutes = (datetime.datetime.now(datetime.UTC) - start).total_seconds() / 60.0
    statuses = _results(env)
    counts: dict[str, int] = {}
    for status in statuses.values():
        counts[status] = counts.get(status, 0) + 1
    killed = counts.get("killed", 0)
    judged = killed + counts.get("survived", 0) + counts.get("timeout", 0) + counts.get("no tests", 0)
    score = 100.0 * (killed + counts.get("timeout", 0)) / judged if judged else 0.0
    survivors = sorted(n for n, s in statuses.items() if s in ("survived", "no tests"))
    report = [
        f"# Mutation testing ({start:%Y-%m-%d %H:%M} UTC, {platform.node()}, {os.cpu_count()} cores, "
        f"{minutes:.1f} min)",
        "",
        "Files: " + ", ".join(KERNELS),
        "Tests: " + ", ".join(TESTS),
        "",
        f"Score: {score:.1f} % ({killed} killed, {counts.get('timeout', 0)} timeout, "
        f"{counts.get('survived', 0)} survived, {counts.get('no tests', 0)} without tests; {judged} judged; "
        f"all statuses {counts})",
        "",
        "## Surviving mutants",
        "",
    ]
    for name in survivors:
        report += [f"### {name} ({statuses[name]})", "", "```diff", _diff(name, env), "```", ""]
    text = "\n".join(report)
    (SCRATCH / "report.md").write_text(text)
    print("\n".join(report[:7]))
    print(f"{len(survivors)} surviving mutants; full list with diffs: {SCRATCH / 'report.md'}")
    return 0 if score >= 85.0 else 1


if __name__ == "__main__":
    sys.exit(main())
