"""The `cosim` command line: run, sweep, post-process, check, inspect run logs and print the schemas.

    cosim run SCENARIO.toml [--out DIR] [--set key=value ...]
    cosim sweep SWEEP.toml [--workers N | --scheduler tcp://HOST:8786] [--out DIR]
    cosim post RUN.h5 [--out DIR]
    cosim check [RESULTS]
    cosim inspect RUN.h5
    cosim schema [--scenario | --log]

User errors (bad scenario, bad run log or result file, a bad option value, a failed run) print one line
``cosim: error: ...`` on stderr and exit with status 2; a traceback means a bug. The simulation
(`cosim.simulation`), the post-processing (`cosim.post`) and the paper check (`cosim.paper_check`) are
imported inside their subcommands, so the other subcommands work while one of them is missing or
broken. Files are read and written through their format modules (`cosim.log`, `cosim.files`).
"""
from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import quantities as q
from cosim.errors import CosimError

logger = logging.getLogger("cosim")

RESULTS = Path("results")
EXIT_USER_ERROR = 2


def _import(module: str, name: str, command: str):
    """A function from an optional module, or CosimError saying the subcommand is unavailable."""
    import importlib

    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as e:
        raise CosimError(f"cosim {command} is not available: {type(e).__name__}: {e}") from None


def _out(text: str = "") -> None:
    """Command output (the CLI's product, so it goes to stdout rather than to logging)."""
    sys.stdout.write(text + "\n")


def _run_one(scenario, out_dir: Path, post: bool, progress: bool) -> dict[str, Any]:
    """Run one scenario into out_dir/run.h5, then post-process into out_dir if cosim.post is available."""
    run = _import("cosim.simulation", "run", "run")
    out_dir.mkdir(parents=True, exist_ok=True)
    run_h5 = Path(run(scenario, out_dir / "run.h5", progress=progress))
    result: dict[str, Any] = {"name": scenario.name, "run": str(run_h5), "summary": None}
    if post:
        try:
            post_run = _import("cosim.post", "post_run", "post")
        except CosimError as e:
            logger.warning("%s; run log written, post-processing skipped", e)
            result["post_error"] = str(e)
        else:
            result["summary"] = post_run(run_h5, out_dir)
    return result


def _sweep_worker(scenario, out_dir: str, post: bool) -> dict[str, Any]:
    """One sweep point in a worker process: never raises, reports errors as data."""
    try:
        return {"status": "ok", **_run_one(scenario, Path(out_dir), post, progress=False)}
    except Exception as e:  # a failed point must not stop the other points of the sweep
        return {"status": "failed", "name": scenario.name, "error": f"{type(e).__name__}: {e}"}


# -- subcommands -------------------------------------------------------------------------------------


def cmd_run(args: argparse.Namespace) -> int:
    from cosim.scenario import Scenario, parse_sets

    scenario = Scenario.from_toml(args.scenario)
    overrides = parse_sets(args.set)
    if overrides:
        scenario = scenario.with_overrides(overrides)
    out_dir = Path(args.out) if args.out else RESULTS / scenario.name
    logger.info("running %s: %.1f m at %.1f km/h, %d steps", scenario.name, scenario.run_distance,
                scenario.operation.speed_kmh, scenario.n_steps)
    result = _run_one(scenario, out_dir, post=not args.no_post, progress=not args.quiet)
    _out(f"run log: {result['run']}")
    if result["summary"] is not None:
        _out(f"results: {out_dir}/ (summary.json, figures/, table_*.csv)")
    elif "post_error" in result:
        _out(f"post-processing skipped: {result['post_error']}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from cosim.scenario import load_sweep

    scenarios = load_sweep(args.sweep)
    out_root = Path(args.out) if args.out else RESULTS / Path(args.sweep).stem
    out_root.mkdir(parents=True, exist_ok=True)
    jobs = [(s, str(out_root / s.name), not args.no_post) for s in scenarios]
    logger.info("sweep %s: %d scenarios into %s", args.sweep, len(jobs), out_root)
    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError as e:
            raise CosimError(f"--scheduler needs dask.distributed, which is not installed ({e}); "
                             f"install 'dask[distributed]' or use --workers N") from None
        with Client(args.scheduler) as client:
            futures = [client.submit(_sweep_worker, *job, pure=False) for job in jobs]
            results = client.gather(futures)
    elif args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            results = list(pool.map(_sweep_worker, *zip(*jobs, strict=True)))
    else:
        results = [_sweep_worker(*job) for job in jobs]
    from cosim.files import write_sweep_index

    index = write_sweep_index(out_root / "sweep.json", args.sweep, results)
    width = max(len(r["name"]) for r in results)
    for r in results:
        _out(f"{r['name']:{width}s}  {r['status']:6s}  {r.get('run') or r.get('error')}")
    failed = [r for r in results if r["status"] != "ok"]
    _out(f"sweep index: {index}")
    if failed:
        raise CosimError(f"{len(failed)} of {len(results)} sweep scenarios failed (see {index})")
    return 0


def cmd_post(args: argparse.Namespace) -> int:
    from cosim.log import open_run

    with open_run(args.run) as log:  # a clear RunLogError before post-processing starts
        run_h5 = log.path
    post_run = _import("cosim.post", "post_run", "post")
    out_dir = Path(args.out) if args.out else run_h5.parent
    summary = post_run(run_h5, out_dir)
    _out(f"results: {out_dir}/")
    if isinstance(summary, dict):
        _out(json.dumps(summary, indent=2, default=str))
    return 0


def cmd_multipass(args: argparse.Namespace) -> int:
    from cosim.scenario import Scenario, parse_sets

    scenario = Scenario.from_toml(args.scenario)
    overrides = parse_sets(args.set)
    if overrides:
        scenario = scenario.with_overrides(overrides)
    multipass = _import("cosim.post.evolution", "multipass", "multipass")
    params_cls = _import("cosim.post.evolution", "MultipassParams", "multipass")
    post_multipass = _import("cosim.post.report", "post_multipass", "multipass")
    # `cosim check` reads results/<name>/multipass/multipass.h5 (cosim.paper_check).
    out_dir = Path(args.out) if args.out else RESULTS / scenario.name / "multipass"
    for option, value in (("--vehicles", args.vehicles), ("--initial-vehicles", args.initial_vehicles)):
        q.integer(option, value, minimum=1)
    for option, value in (("--resimulate-floor-um", args.resimulate_floor_um),
                          ("--update-floor-um", args.update_floor_um)):
        q.positive(option, value, "um")
    params = params_cls(max_vehicles=args.vehicles, initial_vehicles=args.initial_vehicles,
                        resimulate_absolute=args.resimulate_floor_um * 1e-6,
                        update_absolute=args.update_floor_um * 1e-6)
    from cosim import run as run_scenario

    def runner(scenario, out, **kw):  # multipass shows its own progress bar over vehicles
        return run_scenario(scenario, out, progress=False, **kw)

    result = multipass(scenario, out_dir, params, runner=runner, progress=not args.quiet)
    post_multipass(result, out_dir, speed=scenario.operation.speed)
    _out(f"multipass results: {out_dir}/ (multipass.h5, figures/corrugation_grade.png)")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    check = _import("cosim.paper_check", "check", "check")
    result = check(Path(args.results))
    if hasattr(result, "to_markdown"):
        _out(result.to_markdown())
    if args.out:
        from cosim.check_report import write_report
        from cosim.paper_check import plot_paper_comparison

        md, csv_path = write_report(result, args.out)
        figure = plot_paper_comparison(args.results, Path(args.out) / "paper_comparison.png")
        _out(f"written: {md}, {csv_path}" + (f", {figure}" if figure else ""))
    elif result is not None:
        _out(result if isinstance(result, str) else json.dumps(result, indent=2, default=str))
    passed = getattr(result, "passed", None)
    if passed is None and isinstance(result, dict):
        passed = result.get("passed")
    return 1 if passed is False else 0


def cmd_inspect(args: argparse.Namespace) -> int:
    from cosim.log import inspect

    _out(inspect(args.run))
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    import cosim.schema as schema
    from cosim.scenario import Scenario

    parts = []
    if not args.scenario:
        parts.append(schema.describe())
    if not args.log:
        parts.append(Scenario.describe())
    _out("\n\n".join(parts))
    return 0


# -- parser ------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    verbosity = argparse.ArgumentParser(add_help=False)
    verbosity.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS,
                           help="more log output (-v info, -vv debug)")
    parser = argparse.ArgumentParser(prog="cosim", parents=[verbosity],
                                     description="Rail corrugation co-simulation on curved metro track.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("run", parents=[verbosity], help="run one scenario (then post-process)")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", help="output folder (default results/<scenario name>)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a scenario key, e.g. --set track.radius=400 (repeatable)")
    p.add_argument("--no-post", action="store_true", help="only write the run log")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("sweep", parents=[verbosity], help="run every scenario of a sweep file")
    p.add_argument("sweep", help="sweep TOML file ([sweep] base + grid)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=1, help="local worker processes (default 1)")
    where.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://HOST:8786")
    p.add_argument("--out", help="output folder (default results/<sweep file stem>)")
    p.add_argument("--no-post", action="store_true", help="only write the run logs")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("post", parents=[verbosity], help="post-process a run log")
    p.add_argument("run", help="run.h5 (or the folder holding it)")
    p.add_argument("--out", help="output folder (default: the run log's folder)")
    p.set_defaults(func=cmd_post)

    p = sub.add_parser("multipass", parents=[verbosity],
                       help="multi-pass wear evolution (superposition model, paper Sec. 3.2)")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", help="output folder (default results/<scenario name>/multipass)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="override a scenario key (repeatable)")
    p.add_argument("--vehicles", type=int, default=80_000, help="total vehicles (default 80000, Fig. 9)")
    p.add_argument("--initial-vehicles", type=int, default=100, help="vehicles in the first update")
    p.add_argument("--resimulate-floor-um", type=float, default=0.3, metavar="UM",
                   help="re-simulate once the high-passed profile changed by this much at least [um] "
                        "(default 0.3; cosim.post.evolution.MultipassParams.resimulate_absolute)")
    p.add_argument("--update-floor-um", type=float, default=0.1, metavar="UM",
                   help="largest profile change of an update while the corrugation is smaller [um] "
                        "(default 0.1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_multipass)

    p = sub.add_parser("check", parents=[verbosity], help="compare results with the paper's numbers")
    p.add_argument("results", nargs="?", default=str(RESULTS), help="results folder (default results)")
    p.add_argument("--out", help="also write paper_check.md, paper_check.csv and paper_comparison.png here")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("inspect", parents=[verbosity], help="summarise a run log")
    p.add_argument("run", help="run.h5 (or the folder holding it)")
    p.set_defaults(func=cmd_inspect)

    p = sub.add_parser("schema", parents=[verbosity], help="print the run-log schema and the scenario keys")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--scenario", action="store_true", help="only the scenario key table")
    which.add_argument("--log", action="store_true", help="only the run-log schema")
    p.set_defaults(func=cmd_schema)
    return parser


def _configure_logging(verbose: int) -> None:
    level = logging.WARNING if verbose <= 0 else logging.INFO if verbose == 1 else logging.DEBUG
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    logging.getLogger().setLevel(level)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `cosim` console script; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse exits on --help and on usage errors (status 2)
        return int(e.code or 0)
    _configure_logging(getattr(args, "verbose", 0))
    try:
        q.integer("--workers", getattr(args, "workers", 1), minimum=1)
        return int(args.func(args) or 0)
    except (CosimError, q.ParameterError) as e:  # ScenarioError, RunLogError, a bad option, ...: user-facing
        message = " ".join(str(e).split())  # one line, whatever the message holds
        sys.stderr.write(f"cosim: error: {message}\n")
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        sys.stderr.write("cosim: interrupted\n")
        return 130
