"""Benchmark: wall time per simulated second of the car on rigid and flexible track, contact in the residual.

The B-type car (``btype_guangzhou``, AW2) runs at 50 km/h at dt = 7e-5 s (14,286 steps per simulated
second) on tangent track and on an R = 300 m curve with 100 mm cant; every run integrates
``--duration`` simulated seconds after a short settling run and is repeated ``--repeat`` times.
Printed per case: median wall time per simulated second, per step, and the per-step breakdown

* contact evaluation: time inside ``ContactModel.evaluate`` (kinematics, Hertz, FASTSIM; on flexible
  track including the implicit contact-rail solve) summed over the residual evaluations of a step
  (measured by wrapping the method);
* flexible track only: the rails' step prediction (``FlexibleRail.begin_step``, two
  ``ModalRail.predict``) and commit (``FlexibleRail.commit``, two ``ModalRail.step``) per step, and the
  contact-rail iterations per evaluation.  On the rail window (``RailWindow``, the default) a step's
  commit and the next step's prediction are one compiled call (``RailWindow.commit_and_begin``, since
  2026-12-18): it is counted under "rail commit", and "rail predict" is then only the first step's;
* rest (Exudyn step, mass matrix, Jacobian, Newton, the pre-Newton call that writes the contact forces
  into the system, pre/post-step bookkeeping and logging buffer);

plus Newton iterations and contact evaluations per step, for both creep-update schemes, and with both
track kinds a last line with the per-step cost ratio flexible / rigid of each case (wall and process
CPU time: on a shared machine the CPU ratio is the steadier one).  The header names the Exudyn
module (``exudynCPPfast`` unless ``COSIM_EXUDYN_CHECKED=1``, ``vehicle_models``) and the load average.
The flexible track (``track.flexible = true``, rail modes to 2.5 kHz, full modal damping, 10 m of rail
beyond the wheels' path) is built once per case before the clock starts (its mode computation is printed
separately; ``OPENBLAS_NUM_THREADS=1`` matters: the eigen solver is ~10x slower with threads fighting
over 2 busy cores).  The machine is shared (2 cores, other jobs): medians of a few repetitions,
process CPU time printed alongside.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/vehicle.py [--duration 1.0] [--repeat 3]
[--tracks rigid,flexible] [--transient relaxation,steady] [--wheelsets rigid,flexible] [--rail-head]``
from the project root (``--wheelsets rigid,flexible`` adds the flexible wheelset's line per track kind,
``--rail-head`` the line of the contact at the rail head: issue 12).
"""
from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from contact.model import CouplingOptions  # noqa: E402
from cosim.assembly import build_simulation  # noqa: E402
from cosim.scenario import Scenario  # noqa: E402
from cosim.timeloop import integrate  # noqa: E402


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def _scenario(radius: float, cant_mm: float, duration: float, flexible: bool = False,
              transient: str = "relaxation", wheelsets: str = "rigid",
              contact_point: str = "axis") -> Scenario:
    return Scenario.from_dict({
        "vehicle": {"wheelset_model": wheelsets},
        "contact": {"transient_creep": transient},
        "name": "bench_vehicle",
        "track": {"radius": radius, "cant_mm": cant_mm,
                  "tangent_length": 0.0 if radius == float("inf") else 5.0,
                  "transition_length": 0.0 if radius == float("inf") else 20.0,
                  "curve_length": 200.0, "flexible": flexible, "rail_contact_point": contact_point},
        "operation": {"speed_kmh": 50.0},
        "solver": {"start": "steady", "duration": duration},
    })


def _timed(obj, name: str, timer: dict, key: str) -> None:
    """Wrap obj.name so that its wall time accumulates in timer[key]."""
    method = getattr(obj, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        result = method(*args, **kwargs)
        timer[key] += time.perf_counter() - t0
        return result

    setattr(obj, name, wrapper)


def _one(radius: float, cant_mm: float, creep_update: str, duration: float, flexible: bool = False,
         transient: str = "relaxation", wheelsets: str = "rigid", contact_point: str = "axis") -> dict:
    t_build = time.perf_counter()
    scenario = _scenario(radius, cant_mm, duration, flexible, transient, wheelsets, contact_point)
    sim = build_simulation(scenario,
                           options=CouplingOptions(creep_update=creep_update), settle_time=0.05)
    t_build = time.perf_counter() - t_build
    model = sim.model
    timer = {"contact": 0.0, "predict": 0.0, "commit": 0.0}
    _timed(model, "evaluate", timer, "contact")
    if sim.rail is not None:
        _timed(sim.rail, "begin_step", timer, "predict")
        _timed(sim.rail, "commit", timer, "commit")
        if hasattr(sim.rail, "commit_and_begin"):  # a step's commit and the next prediction in one call
            _timed(sim.rail, "commit_and_begin", timer, "commit")
    cpu0 = time.process_time()
    stats = integrate(sim, duration)
    cpu = time.process_time() - cpu0
    steps = stats["steps"]
    rail = stats.get("rail", {})
    return {
        "wall_per_second": stats["wall_time"] / (duration + sim.settle_time),
        "cpu_per_second": cpu / (duration + sim.settle_time),
        "us_per_step": 1e6 * stats["wall_time"] / steps,
        "contact_us_per_step": 1e6 * timer["contact"] / steps,
        "predict_us_per_step": 1e6 * timer["predict"] / steps,
        "commit_us_per_step": 1e6 * timer["commit"] / steps,
        "newton_per_step": stats["newton_iterations"] / steps,
        "evaluations_per_step": stats["contact_evaluations"] / steps,
        "jacobians_per_1000_steps": 1000.0 * stats["jacobians"] / steps,
        "rail_iterations_per_evaluation": rail.get("iterations", 0) / max(rail.get("solves", 1), 1),
        "build_time": t_build,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions per case (median)")
    parser.add_argument("--tracks", default="rigid,flexible",
                        help="comma-separated track kinds to run: rigid, flexible")
    parser.add_argument("--transient", default="relaxation",
                        help="comma-separated contact.transient_creep models to run (relaxation, steady); "
                             "with both, a last line gives the per-step cost ratio relaxation / steady")
    parser.add_argument("--wheelsets", default="rigid",
                        help="comma-separated vehicle.wheelset_model values (rigid, flexible); flexible "
                             "adds, per track kind, a line for the R = 300 m case with per-step creep "
                             "(R300 flexible ws) and a last line with its cost ratio to rigid wheelsets")
    parser.add_argument("--rail-head", action="store_true",
                        help="add a line for the R = 300 m flexible-track case with per-step creep and the "
                             "contact forces at the rail head (track.rail_contact_point = \"head\", issue "
                             "12) and its cost ratio to the axis contact")
    args = parser.parse_args(argv)
    transients = [t.strip() for t in args.transient.split(",") if t.strip()]
    kinds = [k.strip() for k in args.tracks.split(",") if k.strip()]
    unknown = sorted(set(kinds) - {"rigid", "flexible"})
    if unknown:
        parser.error(f"unknown track kind(s) {unknown}; known: rigid, flexible")
    import exudyn

    print(f"bench/vehicle.py on {_cpu()}, {platform.python_version()}, Exudyn {exudyn.__version__} "
          f"({exudyn._compiledModuleName}), dt = 7e-5 s, 50 km/h, {args.duration:g} s simulated x "
          f"{args.repeat}, load average {_load()}")
    cases = [("tangent", float("inf"), 0.0), ("R300 cant 100 mm", 300.0, 100.0)]
    per_step_us = {}
    for kind in kinds:
        flexible = kind == "flexible"
        for label, radius, cant in cases:
            for scheme, transient in ((s, t) for s in ("residual", "per_step") for t in transients):
                runs = [_one(radius, cant, scheme, args.duration, flexible, transient)
                        for _ in range(args.repeat)]
                med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
                rest = med["us_per_step"] - med["contact_us_per_step"] - med["predict_us_per_step"] \
                    - med["commit_us_per_step"]
                rail = (f" + rail predict {med['predict_us_per_step']:.0f} us + rail commit "
                        f"{med['commit_us_per_step']:.0f} us") if flexible else ""
                print(f"{kind:8s} {label:18s} creep={scheme:8s} {transient:10s}: wall "
                      f"{med['wall_per_second']:.2f} s per simulated s (cpu {med['cpu_per_second']:.2f} s), "
                      f"{med['us_per_step']:.0f} us/step = "
                      f"contact {med['contact_us_per_step']:.0f} us{rail} + rest {rest:.0f} us; "
                      f"Newton {med['newton_per_step']:.2f}/step, contact evaluations "
                      f"{med['evaluations_per_step']:.2f}/step, "
                      f"Jacobians {med['jacobians_per_1000_steps']:.1f} per 1000 steps"
                      + (f", rail iterations {med['rail_iterations_per_evaluation']:.2f}/evaluation, "
                         f"build {med['build_time']:.1f} s" if flexible else ""))
                per_step_us[(kind, label, scheme, transient)] = (med["wall_per_second"],
                                                                 med["cpu_per_second"])
    wheelset_models = [w.strip() for w in args.wheelsets.split(",") if w.strip()]
    unknown = sorted(set(wheelset_models) - {"rigid", "flexible"})
    if unknown:
        parser.error(f"unknown wheelset model(s) {unknown}; known: rigid, flexible")
    if "flexible" in wheelset_models:  # the flexible wheelset (issue 12): R = 300 m, per-step creep
        ratios = []
        for kind in kinds:
            runs = [_one(300.0, 100.0, "per_step", args.duration, kind == "flexible", transients[0],
                         "flexible") for _ in range(args.repeat)]
            med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
            rest = med["us_per_step"] - med["contact_us_per_step"] - med["predict_us_per_step"] \
                - med["commit_us_per_step"]
            print(f"{kind:8s} {'R300 flexible ws':18s} creep=per_step {transients[0]:10s}: wall "
                  f"{med['wall_per_second']:.2f} s per simulated s (cpu {med['cpu_per_second']:.2f} s), "
                  f"{med['us_per_step']:.0f} us/step = contact {med['contact_us_per_step']:.0f} us + rest "
                  f"{rest:.0f} us; Newton {med['newton_per_step']:.2f}/step, build {med['build_time']:.1f} s")
            rigid_ws = per_step_us[(kind, "R300 cant 100 mm", "per_step", transients[0])]
            ratios.append(f"{kind} track {med['wall_per_second'] / rigid_ws[0]:.2f} "
                          f"(cpu {med['cpu_per_second'] / rigid_ws[1]:.2f})")
        print("per-step cost ratio flexible / rigid wheelsets, R300 creep=per_step (wall): "
              + ", ".join(ratios))
    if args.rail_head and "flexible" in kinds:  # the loaded rail head (issue 12): R300, per-step creep
        runs = [_one(300.0, 100.0, "per_step", args.duration, True, transients[0], "rigid", "head")
                for _ in range(args.repeat)]
        med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        rest = med["us_per_step"] - med["contact_us_per_step"] - med["predict_us_per_step"] \
            - med["commit_us_per_step"]
        print(f"flexible {'R300 rail head':18s} creep=per_step {transients[0]:10s}: wall "
              f"{med['wall_per_second']:.2f} s per simulated s (cpu {med['cpu_per_second']:.2f} s), "
              f"{med['us_per_step']:.0f} us/step = contact {med['contact_us_per_step']:.0f} us + rail "
              f"predict {med['predict_us_per_step']:.0f} us + rail commit {med['commit_us_per_step']:.0f} us "
              f"+ rest {rest:.0f} us; Newton {med['newton_per_step']:.2f}/step, rail iterations "
              f"{med['rail_iterations_per_evaluation']:.2f}/evaluation, build {med['build_time']:.1f} s")
        axis = per_step_us[("flexible", "R300 cant 100 mm", "per_step", transients[0])]
        print(f"per-step cost ratio rail head / axis, R300 flexible creep=per_step (wall): "
              f"{med['wall_per_second'] / axis[0]:.2f} (cpu {med['cpu_per_second'] / axis[1]:.2f})")
    if set(transients) >= {"relaxation", "steady"}:
        ratios = []
        for kind in kinds:
            for label, _, _ in cases:
                for scheme in ("residual", "per_step"):
                    lag = per_step_us[(kind, label, scheme, "relaxation")]
                    steady = per_step_us[(kind, label, scheme, "steady")]
                    ratios.append(f"{kind} {label} creep={scheme} {lag[0] / steady[0]:.3f} "
                                  f"(cpu {lag[1] / steady[1]:.3f})")
        print("per-step cost ratio relaxation / steady (wall): " + ", ".join(ratios))
    if len(kinds) == 2 and len(transients) == 1:
        ratios = []
        for label, _, _ in cases:
            for scheme in ("residual", "per_step"):
                flex = per_step_us[("flexible", label, scheme, transients[0])]
                rigid = per_step_us[("rigid", label, scheme, transients[0])]
                ratios.append(f"{label} creep={scheme} {flex[0] / rigid[0]:.2f} "
                              f"(cpu {flex[1] / rigid[1]:.2f})")
        print("per-step cost ratio flexible / rigid (wall): " + ", ".join(ratios))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
