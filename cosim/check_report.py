"""The paper regression table: its rows (`CheckRow`), the report (`CheckReport`) and its file formats.

A row names the quantity, where the paper (or the closed form) gives it, the reference value, our
value, the tolerance and why, and a status (``PASS``, ``FAIL``, ``NOT RUN``, ``INFO``; see
`cosim.paper_check`, which builds the rows). The report renders as Markdown (what ``cosim check``
prints) and CSV; `write_report` writes both atomically (`cosim.files`).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import quantities as q
from cosim.files import write_text_atomic

__all__ = ["STATUSES", "PASS", "FAIL", "NOT_RUN", "INFO", "CheckRow", "CheckReport", "write_report"]

PASS, FAIL, NOT_RUN, INFO = "PASS", "FAIL", "NOT RUN", "INFO"
STATUSES = (PASS, FAIL, NOT_RUN, INFO)


@dataclass(frozen=True)
class CheckRow:
    """One line of the paper regression table.

    Parameters
    ----------
    quantity : str  What is compared.
    source : str  Where the reference value is printed (paper table/figure/equation, or closed form).
    paper_value : float or None  Reference value [unit] (None: the paper prints none, INFO rows only).
    unit : str  Unit of paper_value and our_value.
    our_value : float or None  Our value [unit]; None exactly when the status is NOT RUN.
    tolerance : str  Tolerance, e.g. "+-5 %", "factor 2".
    tolerance_reason : str  Why that tolerance.
    status : str  One of STATUSES.
    note : str  Which function or file our value comes from, the deviation, caveats.
    """

    quantity: str
    source: str
    paper_value: float | None
    unit: str
    our_value: float | None
    tolerance: str
    tolerance_reason: str
    status: str
    note: str = ""

    def __post_init__(self):
        q.choice("status", self.status, STATUSES)
        for name in ("paper_value", "our_value"):  # a finite number, or None
            value = getattr(self, name)
            object.__setattr__(self, name, None if value is None else q.finite(name, value, self.unit))
        if (self.status == NOT_RUN) != (self.our_value is None):
            raise ValueError(
                f"row {self.quantity!r}: our_value must be None exactly when the status is NOT RUN, "
                f"got status {self.status!r} with our_value {self.our_value!r}"
            )
        if self.status in (PASS, FAIL) and self.paper_value is None:
            raise ValueError(f"row {self.quantity!r}: a {self.status} row needs a paper_value")


_COLUMNS = tuple(f.name for f in CheckRow.__dataclass_fields__.values())


def _format_value(value: float | None) -> str:
    return "—" if value is None else f"{value:.4g}"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


@dataclass(frozen=True)
class CheckReport:
    """The paper regression table.

    rows : tuple of CheckRow.
    passed : bool  True when no row FAILs (NOT RUN and INFO rows do not fail); derived from rows.
    """

    rows: tuple
    passed: bool = field(init=False)

    def __post_init__(self):
        rows = tuple(self.rows)
        for i, row in enumerate(rows):
            if not isinstance(row, CheckRow):
                raise ValueError(f"rows[{i}] must be a CheckRow, got {type(row).__name__}")
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "passed", all(r.status != FAIL for r in rows))

    @property
    def counts(self) -> dict:
        """{status: number of rows} for every status."""
        return {s: sum(r.status == s for r in self.rows) for s in STATUSES}

    def summary_line(self) -> str:
        """One line: the counts and the verdict."""
        counts = ", ".join(f"{n} {s}" for s, n in self.counts.items())
        verdict = "passed" if self.passed else "FAILED"
        return f"{len(self.rows)} rows: {counts} -> {verdict}"

    def to_markdown(self) -> str:
        """Markdown table; the tolerance reasons are numbered footnotes below it."""
        reasons: list[str] = []
        lines = [
            "| Quantity | Source | Paper | Ours | Unit | Tolerance | Status | Note |",
            "|---|---|---:|---:|---|---|---|---|",
        ]
        for r in self.rows:
            if r.tolerance_reason not in reasons:
                reasons.append(r.tolerance_reason)
            mark = f" [{reasons.index(r.tolerance_reason) + 1}]"
            lines.append(
                "| "
                + " | ".join(
                    _cell(c)
                    for c in (
                        r.quantity,
                        r.source,
                        _format_value(r.paper_value),
                        _format_value(r.our_value),
                        r.unit,
                        r.tolerance + mark,
                        f"**{r.status}**" if r.status == FAIL else r.status,
                        r.note,
                    )
                )
                + " |"
            )
        lines.append("")
        lines.append(self.summary_line())
        lines.append("")
        lines.append("Tolerance reasons:")
        lines += [f"[{i + 1}] {reason}" for i, reason in enumerate(reasons)]
        return "\n".join(lines)

    def to_csv(self) -> str:
        """CSV text, one line per row, the CheckRow fields as columns (empty for None)."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(_COLUMNS)
        for r in self.rows:
            writer.writerow(["" if getattr(r, c) is None else getattr(r, c) for c in _COLUMNS])
        return buffer.getvalue()

def write_report(report: CheckReport, out_dir) -> tuple[Path, Path]:
    """Write ``paper_check.md`` and ``paper_check.csv`` into `out_dir` (created); return their paths.

    Each file is written under a temporary name and renamed, so a failed write leaves no file with the
    final name.
    """
    if not isinstance(report, CheckReport):
        raise ValueError(f"report must be a CheckReport, got {type(report).__name__}")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out_dir must be a folder, got the file {out}")
    out.mkdir(parents=True, exist_ok=True)
    md, csv_path = out / "paper_check.md", out / "paper_check.csv"
    write_text_atomic(md, "# Paper regression check\n\n" + report.to_markdown() + "\n")
    write_text_atomic(csv_path, report.to_csv())
    return md, csv_path
