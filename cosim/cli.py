"""The `cosim` command line: run, sweep, post-process, check, inspect run logs and print the schemas.

    cosim run SCENARIO.toml [--out DIR] [--set key=value ...]
    cosim sweep SWEEP.toml [--workers N | --scheduler tcp://HOST:8786] [--out DIR]
    cosim sweep-table SWEEP_FOLDER
    cosim multipass SCENARIO.toml [--out DIR] [--resume | --restart] ...
    cosim post RUN.h5 [--out DIR]
    cosim check [RESULTS]
    cosim inspect RUN.h5
    cosim schema [--scenario | --log]
    cosim modes SCENARIO.toml [--wheelset rigid|flexible|both] [--f-max HZ] [--contact-point head|axis] ...

Every command that writes holds its output folder exclusively and commits complete results only
(`cosim.outdir`); SIGINT and SIGTERM end it with one line, status 130 / 143, keeping the work done
(`cosim.interrupts`). User errors (bad scenario, bad run log or result file, a bad option value, a
failed run) print one line ``cosim: error: ...`` on stderr and exit with status 2; a traceback means a
bug. The simulation (`cosim.simulation`), the post-processing (`cosim.post`) and the paper check
(`cosim.paper_check`) are imported inside their subcommands, so the other subcommands work while one
of them is missing or broken. Files are read and written through their format modules (`cosim.log`,
`cosim.files`).
"""
from __future__ import annotations

import argparse
import json
import logging
import signal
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


def _identity_fields(run_h5: Path) -> dict[str, Any]:
    from cosim.files import run_identity

    return {"run_log": run_identity(run_h5)}


def _run_one(scenario, out_dir: Path, post: bool, progress: bool) -> dict[str, Any]:
    """Run one scenario into out_dir/run.h5, then post-process into out_dir if cosim.post is available.

    Everything is written in the folder's staging area and committed together with its manifest only
    when complete (`cosim.outdir`): a failed or interrupted run leaves the previous results untouched.
    """
    from cosim.outdir import OutputFolder

    run = _import("cosim.simulation", "run", "run")
    with OutputFolder(out_dir, "run") as folder:
        staged = Path(run(scenario, folder.staging / "run.h5", progress=progress))
        result: dict[str, Any] = {"name": scenario.name, "run": str(out_dir / staged.name), "summary": None}
        if post:
            try:
                post_run = _import("cosim.post", "post_run", "post")
            except CosimError as e:
                logger.warning("%s; run log written, post-processing skipped", e)
                result["post_error"] = str(e)
            else:
                result["summary"] = post_run(staged, folder.staging)
        folder.commit({"scenario": scenario.name, **_identity_fields(staged)})
    return result


def _point_complete(scenario, out_dir: Path, post: bool) -> bool:
    """Whether a sweep point's folder holds the committed, verified results of exactly this scenario."""
    from cosim.files import input_hash, read_manifest, run_identity
    from cosim.log import git_commit, package_version

    try:
        manifest = read_manifest(out_dir)
        if manifest is None or manifest.get("command") != "run" or "run.h5" not in manifest["files"]:
            return False
        if post and "summary.json" not in manifest["files"]:
            return False
        identity = run_identity(out_dir / "run.h5")
    except CosimError:
        return False
    expected = input_hash(scenario.to_toml(), package_version(), git_commit())
    return identity == manifest.get("run_log") and identity["input_hash"] == expected


def _sweep_worker(scenario, out_dir: str, post: bool) -> dict[str, Any]:
    """One sweep point in a worker process: never raises (but for an interrupt), reports errors as data."""
    import time

    import cosim.interrupts as interrupts

    start = time.perf_counter()
    try:
        result = _run_one(scenario, Path(out_dir), post, progress=False)
        return {"status": "ok", **result, "wall_time_s": time.perf_counter() - start}  # run + post
    except Exception as e:  # a failed point must not stop the other points of the sweep
        interrupts.raise_if_received()  # ... but an interrupt wrapped by Exudyn into an error does
        return {"status": "failed", "name": scenario.name, "error": f"{type(e).__name__}: {e}"}


# -- subcommands -------------------------------------------------------------------------------------


def cmd_run(args: argparse.Namespace) -> int:
    from cosim.scenario import Scenario, parse_sets

    scenario = Scenario.from_toml(args.scenario)
    overrides = parse_sets(args.set)
    if overrides:
        scenario = scenario.with_overrides(overrides)
    out_dir = Path(args.out) if args.out else RESULTS / scenario.name
    from cosim.limits import check as check_limits

    check_limits(scenario, out_dir)  # physics and size limits, before anything is written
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
    from cosim.files import write_sweep_index
    from cosim.outdir import OutputFolder
    from cosim.sweep_file import load_sweep

    scenarios = load_sweep(args.sweep)
    names = [s.name for s in scenarios]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:  # two points in one folder would be two writers on one file
        raise CosimError(f"{args.sweep}: grid points share the folder name(s) {', '.join(duplicates)}; "
                         f"make the grid values distinct")
    out_root = Path(args.out) if args.out else RESULTS / Path(args.sweep).stem
    from cosim.limits import check as check_limits

    for s in scenarios:  # every point before the first runs
        check_limits(s, out_root)
    with OutputFolder(out_root, "sweep") as root:  # a second sweep into this --out is refused here
        results: list[dict[str, Any] | None] = [None] * len(scenarios)
        jobs = []
        before = _previous_wall_times(out_root)
        for i, s in enumerate(scenarios):
            if _point_complete(s, out_root / s.name, not args.no_post):
                results[i] = {"status": "ok", "name": s.name, "run": str(out_root / s.name / "run.h5"),
                              "resumed": True, **before.get(s.name, {})}
            else:
                jobs.append((i, (s, str(out_root / s.name), not args.no_post)))
        logger.info("sweep %s: %d scenarios into %s, %d complete already", args.sweep, len(scenarios),
                    out_root, len(scenarios) - len(jobs))
        interrupted = None
        try:
            _sweep_run(args, jobs, results)
        except KeyboardInterrupt as e:
            interrupted = e
        done = [r if r is not None else {"status": "not run", "name": s.name}
                for r, s in zip(results, scenarios, strict=True)]
        write_sweep_index(root.staging / "sweep.json", args.sweep, done)
        table = None if interrupted is not None else _sweep_table(out_root, root.staging)
        root.commit({"sweep": str(args.sweep), "points": names})
    index = out_root / "sweep.json"
    if interrupted is not None:
        raise interrupted
    width = max(len(r["name"]) for r in done)
    for r in done:
        status = "ok*" if r.get("resumed") else r["status"]
        _out(f"{r['name']:{width}s}  {status:6s}  {r.get('run') or r.get('error')}")
    failed = [r for r in done if r["status"] != "ok"]
    _out(f"sweep index: {index}" + (" (* complete before, skipped)" if any(r.get("resumed") for r in done)
                                    else ""))
    if table is not None:
        _out(f"sweep table: {out_root / table}")
    if failed:
        raise CosimError(f"{len(failed)} of {len(done)} sweep scenarios failed (see {index})")
    return 0


def _previous_wall_times(out_root: Path) -> dict[str, dict[str, float]]:
    """{point: {"wall_time_s": ...}} of an earlier sweep.json in the folder (kept for resumed points)."""
    from cosim.files import read_sweep_index

    if not (out_root / "sweep.json").is_file():
        return {}
    try:
        entries = read_sweep_index(out_root / "sweep.json")["results"]
    except CosimError:
        return {}
    return {e["name"]: {"wall_time_s": e["wall_time_s"]} for e in entries
            if isinstance(e.get("wall_time_s"), (int, float))}


def _sweep_table(folder: Path, staging: Path) -> str | None:
    """Write sweep.csv and figures/sweep.png (`cosim.post.sweep_table`) of the sweep in `folder` into
    `staging` (its index already staged there); returns the table's name, or None if it could not be
    built (a warning says why: the points and the index are committed all the same, and
    `cosim sweep-table` rebuilds it)."""
    try:
        from cosim.post.sweep_table import SWEEP_TABLE, write_sweep_outputs

        write_sweep_outputs(folder, staging, marks=_sweep_marks(), index=staging / "sweep.json")
    except Exception as e:  # the table is derived data: never lose the sweep's index over it
        logger.warning("sweep table not written (%s: %s); rebuild it with `cosim sweep-table %s`",
                       type(e).__name__, e, folder)
        return None
    return SWEEP_TABLE


def _sweep_marks() -> dict | None:
    """The paper's values marked in the sweep figure (`cosim.paper_check.sweep_paper_values`), if any."""
    try:
        from cosim.paper_check import sweep_paper_values
    except ImportError:
        return None
    return sweep_paper_values()


def _sweep_run(args: argparse.Namespace, jobs: list, results: list) -> None:
    """Run the sweep points `jobs` [(index, job)], filling `results`; stops at the first interrupt."""
    if not jobs:
        return
    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError as e:
            raise CosimError(f"--scheduler needs dask.distributed, which is not installed ({e}); "
                             f"install 'dask[distributed]' or use --workers N") from None
        with Client(args.scheduler) as client:
            futures = [client.submit(_sweep_worker, *job, pure=False) for _, job in jobs]
            try:
                for (i, _), result in zip(jobs, client.gather(futures), strict=True):
                    results[i] = result
            except KeyboardInterrupt:
                client.cancel(futures)
                raise
    elif args.workers > 1:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        pool = ProcessPoolExecutor(max_workers=args.workers)
        try:
            futures = {pool.submit(_sweep_worker, *job): i for i, job in jobs}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
        except BaseException:
            # stop now: cancel what has not started, and end the running points (their folders keep
            # the previous results, `cosim.outdir`)
            processes = list((pool._processes or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                if process.is_alive():
                    process.terminate()
            for process in processes:
                process.join(timeout=10)
            raise
        pool.shutdown()
    else:
        for i, job in jobs:
            results[i] = _sweep_worker(*job)


def cmd_sweep_table(args: argparse.Namespace) -> int:
    from cosim.outdir import OutputFolder

    folder = Path(args.folder)
    if not (folder / "sweep.json").is_file():
        raise CosimError(f"{folder}: no sweep.json (not a `cosim sweep` output folder)")
    write_sweep_outputs = _import("cosim.post.sweep_table", "write_sweep_outputs", "sweep-table")
    from cosim.files import read_manifest

    with OutputFolder(folder, "sweep") as root:  # not while a sweep writes into the folder
        written = write_sweep_outputs(folder, root.staging, marks=_sweep_marks())
        fields = {k: v for k, v in (read_manifest(folder) or {}).items()
                  if k not in ("format", "files", "complete", "written_utc", "command")}
        root.commit(fields, keep=["sweep.json"])
    _out("written: " + ", ".join(str(folder / p.relative_to(root.staging)) for p in written.values()))
    from cosim.post.sweep_table import SWEEP_TABLE, read_sweep_table, speed_lines

    for line in speed_lines(read_sweep_table(folder / SWEEP_TABLE)):  # the speed study's answer
        _out(line)
    return 0


def cmd_post(args: argparse.Namespace) -> int:
    from cosim.log import open_run
    from cosim.outdir import OutputFolder

    with open_run(args.run) as log:  # a clear RunLogError before post-processing starts
        run_h5 = log.path
    post_run = _import("cosim.post", "post_run", "post")
    out_dir = Path(args.out) if args.out else run_h5.parent
    with OutputFolder(out_dir, "post") as folder:
        summary = post_run(run_h5, folder.staging)
        beside = out_dir.resolve() == run_h5.parent.resolve()
        fields = {**_identity_fields(run_h5), "run_path": run_h5.name if beside else str(run_h5.resolve())}
        folder.commit(fields, keep=[run_h5.name] if beside else [])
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
    from cosim.limits import check as check_limits

    check_limits(scenario, out_dir := Path(args.out) if args.out else RESULTS / scenario.name / "multipass")
    multipass = _import("cosim.post.evolution", "multipass", "multipass")
    params_cls = _import("cosim.post.evolution", "MultipassParams", "multipass")
    post_multipass = _import("cosim.post.report", "post_multipass", "multipass")
    # `cosim check` reads results/<name>/multipass/multipass.h5 (cosim.paper_check): out_dir above
    for option, value in (("--vehicles", args.vehicles), ("--initial-vehicles", args.initial_vehicles)):
        q.integer(option, value, minimum=1)
    for option, value in (("--resimulate-floor-um", args.resimulate_floor_um),
                          ("--update-floor-um", args.update_floor_um)):
        q.positive(option, value, "um")
    params = params_cls(max_vehicles=args.vehicles, initial_vehicles=args.initial_vehicles,
                        resimulate_absolute=args.resimulate_floor_um * 1e-6,
                        update_absolute=args.update_floor_um * 1e-6, wear_feedback=args.wear_feedback)
    from cosim import run as run_scenario
    from cosim.assembly import scenario_rail_profile

    # every pass runs on the scenario's irregularity + roughness plus the accumulated wear: the runner's
    # profile replaces the scenario's, so the multi-pass starts from it, on the wear grid
    initial, _ = scenario_rail_profile(scenario)
    if initial is not None:
        import numpy as np

        s0, s1 = float(initial[0][0]), float(initial[0][-1])
        grid = s0 + params.grid * np.arange(int(np.floor((s1 - s0) / params.grid + 1e-9)) + 1)
        initial = (grid, np.interp(grid, initial[0], initial[1]), np.interp(grid, initial[0], initial[2]))

    def runner(scenario, out, **kw):  # multipass shows its own progress bar over vehicles
        return run_scenario(scenario, out, progress=False, **kw)

    from cosim.outdir import OutputFolder

    with OutputFolder(out_dir, "multipass") as folder:  # one multi-pass per folder
        # multipass.h5 is checkpointed in place after every update (cosim.post.evolution); the figures
        # and table are staged and committed with the manifest
        result = multipass(scenario, out_dir, params, runner=runner, progress=not args.quiet,
                           resume=args.resume, restart=args.restart, initial_profile=initial)
        post_multipass(result, folder.staging, speed=scenario.operation.speed)
        runs = [str(p.relative_to(out_dir)) for p in sorted((out_dir / "runs").glob("pass_*.h5"))]
        folder.commit({"scenario": scenario.name}, keep=["multipass.h5", *runs])
    _out(f"multipass results: {out_dir}/ (multipass.h5, figures/corrugation_grade.png)")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    if not Path(args.results).is_dir():
        raise CosimError(f"results folder not found: {args.results}")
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
    elif result is not None and not hasattr(result, "to_markdown"):  # the table is already printed
        _out(result if isinstance(result, str) else json.dumps(result, indent=2, default=str))
    passed = getattr(result, "passed", None)
    if passed is None and isinstance(result, dict):
        passed = result.get("passed")
    return 1 if passed is False else 0


def cmd_modes(args: argparse.Namespace) -> int:
    """Undamped modes of one wheelset on the scenario's two rails (`vehicle_models.coupled_modes`)."""
    from cosim.outdir import OutputFolder
    from cosim.scenario import Scenario

    scenario = Scenario.from_toml(args.scenario)
    q.positive("--f-max", args.f_max, "Hz")
    q.integer("--n-bays", args.n_bays, minimum=4)
    modes = _import("vehicle_models.coupled_modes", "wheelset_track_modes", "modes")
    cm = sys.modules["vehicle_models.coupled_modes"]
    track = scenario.track
    kinds = ("rigid", "flexible") if args.wheelset == "both" else (args.wheelset,)
    models = {kind: modes(track.support, wheelset=kind, f_max=args.f_max, n_bays=args.n_bays,
                          parameter_set=scenario.vehicle.parameter_set, load_case=scenario.vehicle.load_case,
                          wheel_position=args.position, direction=track.direction,
                          lateral_contact=args.lateral, contact_point=args.contact_point)
              for kind in kinds}
    _out(cm.table_text(models, min_wheelset_share=0.1))
    from cosim.post.superharmonic_table import superharmonic_from_modes

    harmonics = superharmonic_from_modes(models, scenario.operation.speed, track.sleeper_spacing)
    out_dir = Path(args.out) if args.out else RESULTS / scenario.name / "modes"
    with OutputFolder(out_dir, "modes") as folder:
        (folder.staging / "coupled_modes.csv").write_text(cm.csv_text(models))
        harmonics.to_csv(folder.staging / "superharmonic_modes.csv")
        (folder.staging / "superharmonic_modes.md").write_text(
            harmonics.to_markdown(measured=tuple(args.mark or (80.0, 160.0))) + "\n")
        cm.plot_modes(models, folder.staging / "coupled_modes.png", f_max=args.f_max,
                      passing_frequency=scenario.operation.speed / track.sleeper_spacing,
                      measured=tuple(args.mark or (80.0, 160.0)),
                      title=f"{scenario.name}: one wheelset on two rails, undamped")
        folder.commit({"scenario": scenario.name})
    _out(f"results: {out_dir}/")
    return 0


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

    p = sub.add_parser("sweep-table", parents=[verbosity],
                       help="(re)build sweep.csv and figures/sweep.png of a sweep folder")
    p.add_argument("folder", help="output folder of `cosim sweep` (holding sweep.json)")
    p.set_defaults(func=cmd_sweep_table)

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
    p.add_argument("--wear-feedback", choices=("running_band", "point0"), default="running_band",
                   help="wear fed back as the rail's vertical profile: running_band (default: every contact "
                        "point on the rail head's (s, y) grid, cosim.post.wear_grid; gauge-corner and "
                        "flange wear reported on their own) or point0 (the former 1-D wear of contact "
                        "point 0)")
    again = p.add_mutually_exclusive_group()
    again.add_argument("--resume", action="store_true",
                       help="continue the updates an interrupted or stopped multi-pass kept in "
                            "multipass.incomplete.h5 (same scenario and options)")
    again.add_argument("--restart", action="store_true",
                       help="discard such kept updates and start over")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_multipass)

    p = sub.add_parser("check", parents=[verbosity], help="compare results with the paper's numbers")
    p.add_argument("results", nargs="?", default=str(RESULTS), help="results folder (default results)")
    p.add_argument("--out", help="also write paper_check.md, paper_check.csv and paper_comparison.png here")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("modes", parents=[verbosity], help="modes of one wheelset on the scenario's two rails")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--wheelset", choices=("rigid", "flexible", "both"), default="both")
    p.add_argument("--f-max", type=float, default=1000.0, help="highest frequency [Hz] (default 1000)")
    p.add_argument("--n-bays", type=int, default=36, help="bays per rail (default 36)")
    p.add_argument("--position", choices=("midspan", "sleeper"), default="midspan", help="wheel position")
    p.add_argument("--lateral", choices=("free", "stuck"), default="free", help="lateral contact")
    p.add_argument("--contact-point", choices=("head", "axis"), default="head",
                   help="contact on the rail head (default) or on the rail's beam axis")
    p.add_argument("--mark", type=float, action="append", default=None,
                   help="frequency [Hz] to mark (repeatable; default the field site's 80 and 160 Hz)")
    p.add_argument("--out", help="output folder (default results/NAME/modes)")
    p.set_defaults(func=cmd_modes)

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
    import cosim.interrupts as interrupts

    previous = interrupts.install()
    try:
        q.integer("--workers", getattr(args, "workers", 1), minimum=1)
        return int(args.func(args) or 0)
    except (CosimError, q.ParameterError) as e:  # ScenarioError, RunLogError, a bad option, ...: user-facing
        if interrupts.received():  # an interrupt that a library wrapped into an error
            kept = getattr(e, "path", "")  # MultipassStopped: where the completed updates are
            return _interrupted(interrupts.received(),
                                f"{e.vehicles} vehicles done kept in {kept}; continue with --resume"
                                if kept else "")
        message = " ".join(str(e).split())  # one line, whatever the message holds
        sys.stderr.write(f"cosim: error: {message}\n")
        return EXIT_USER_ERROR
    except OSError as e:  # the machine refused: full disk (ENOSPC), read-only or vanished folder, ...
        if interrupts.received():
            return _interrupted(interrupts.received())
        sys.stderr.write(f"cosim: error: {' '.join(str(e).split())}\n")
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        return _interrupted(interrupts.received() or "SIGINT")
    finally:
        interrupts.restore(previous)  # an in-process caller (tests) gets its handlers back


def _interrupted(signal_name: str, detail: str = "") -> int:
    """One line for an interrupt; exit status 128 + the signal number (130 SIGINT, 143 SIGTERM)."""
    detail = detail or "completed results were kept, unfinished ones discarded"
    sys.stderr.write(f"cosim: interrupted ({signal_name}); {detail}\n")
    return 128 + int(getattr(signal, signal_name, signal.SIGINT))
