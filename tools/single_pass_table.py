"""One-pass table of issue 12: the fastest-growing bands of single runs against the coupled modes near
them, per configuration (e.g. rigid / flexible wheelsets, contact on the rail axis / at the head).

Input: run folders (``cosim run SCENARIO.toml ... --out FOLDER``), one per configuration, each with its
label.  From each it reads ``table_growth_rate.csv`` (``cosim.post.growth_rate``: growth rate per vehicle
of the running-band wear against the roughness, per one-third-octave band) and ``table_wear_spectrum.csv``
(the single pass's wear level), and optionally a coupled-mode table (``cosim modes``'
``superharmonic_modes.csv``, or the concatenation in results/summaries/field_site/
superharmonic_coupled_modes.csv) to list the modes within the band of each of the fastest bands.

Usage: ``python tools/single_pass_table.py LABEL=FOLDER [LABEL=FOLDER ...] [--modes MODES.csv]
[--top 3] [--csv OUT.csv]``; prints Markdown: per configuration and rail the three fastest bands
(wavelength [mm], frequency [Hz] at the run's speed, growth rate per vehicle), the rates of the measured
bands 208 / 104 mm (the nearest bands 200 / 100 mm) and the single-pass wear peak.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

RAILS = (("left", "inner"), ("right", "outer"))
BAND_EDGE = 2.0 ** (1.0 / 6.0)  # one-third octave: a band spans f / 2^(1/6) .. f * 2^(1/6)


def _read(folder: Path, name: str, column: str) -> dict:
    path = folder / name
    if not path.is_file():
        raise SystemExit(f"single_pass_table: {path} not found (a `cosim run` output folder?)")
    out = {}
    with path.open() as handle:
        for row in csv.DictReader(handle):
            key = (row["side"], float(row["nominal_wavelength_mm"]))
            out[key] = (float(row["frequency_hz"]), float(row[column]))
    return out


def _modes(path: Path | None) -> list[dict]:
    if path is None:
        return []
    with path.open() as handle:
        return list(csv.DictReader(handle))


def _near(modes: list[dict], frequency: float, wheelset_model: str) -> str:
    lo, hi = frequency / BAND_EDGE, frequency * BAND_EDGE
    hits = [m for m in modes if lo <= float(m["frequency_hz"]) <= hi
            and m.get("wheelset_model", wheelset_model) == wheelset_model
            and m.get("lateral_contact", "free") == "free" and m.get("contact_point", "head") == "head"]
    return "; ".join(f"{float(m['frequency_hz']):.1f} Hz {m['type']}" for m in hits) or "-"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="LABEL=FOLDER")
    parser.add_argument("--modes", type=Path, default=None, help="coupled-mode CSV (cosim modes)")
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--csv", type=Path, default=None)
    args = parser.parse_args(argv)
    modes = _modes(args.modes)
    rows = []
    print("| configuration | rail | fastest bands: mm / Hz / rate per vehicle (coupled modes in the band) "
          "| 200 mm rate | 100 mm rate | wear peak mm / Hz / dB |")
    print("|---|---|---|---|---|---|")
    for item in args.runs:
        label, _, folder = item.partition("=")
        if not folder:
            raise SystemExit(f"single_pass_table: expected LABEL=FOLDER, got {item!r}")
        growth = _read(Path(folder), "table_growth_rate.csv", "growth_rate_per_vehicle")
        wear = _read(Path(folder), "table_wear_spectrum.csv", "level_db_re_1um_per_vehicle")
        wheelset_model = "flexible" if "flexible" in label else "rigid"
        for side, rail in RAILS:
            bands = {lam: v for (s, lam), v in growth.items()
                     if s == side and 20.0 <= lam <= 1000.0 and math.isfinite(v[1])}
            top = sorted(bands, key=lambda lam: -bands[lam][1])[: args.top]
            text = ", ".join(f"{lam:g} / {bands[lam][0]:.0f} / {bands[lam][1]:.2e} "
                             f"({_near(modes, bands[lam][0], wheelset_model)})" for lam in top)
            levels = {lam: v for (s, lam), v in wear.items() if s == side and 20.0 <= lam <= 1000.0}
            peak = max(levels, key=lambda lam: levels[lam][1])
            print(f"| {label} | {rail} | {text} | {bands[200.0][1]:.2e} | {bands[100.0][1]:.2e} | "
                  f"{peak:g} / {levels[peak][0]:.0f} / {levels[peak][1]:.1f} |")
            for lam in sorted(bands, reverse=True):
                rows.append({"configuration": label, "rail": rail, "nominal_wavelength_mm": lam,
                             "frequency_hz": round(bands[lam][0], 2),
                             "growth_rate_per_vehicle": bands[lam][1],
                             "single_pass_wear_db_re_1um_per_vehicle": levels[lam][1]})
    if args.csv is not None:
        with args.csv.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
