"""A diagnosis on screen and on disk: the ranked table, ``diagnosis.csv``, ``summary.csv`` and
the heatmap ``diagnosis.png``."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from seqreward.diagnosis.calibration import Calibration
from seqreward.diagnosis.core import MARGIN_TIE, Diagnosis, RewardVariant
from seqreward.io import save_figure, write_csv, write_text

__all__ = ["format_table", "plot_diagnosis", "rank_heatmap", "verdict_lines", "write_diagnosis"]

ROW_FIELDS = [
    "method",
    "temperature",
    "factor",
    "options",
    "reference",
    "role",
    "return",
    "undiscounted",
    "rank",
    "flags",
]
SUMMARY_FIELDS = [
    "method",
    "temperature",
    "factor",
    "options",
    "true_return",
    "rank",
    "ranked",
    "best_other",
    "margin",
    "near_share",
    "flags",
    "recommended",
]


def _ranked(diagnosis: Diagnosis) -> list[dict]:
    """The summary rows from the best to the worst: unflagged first, then by rank and margin."""
    return sorted(diagnosis.summary, key=lambda s: (bool(s["flags"]), s["rank"], -s["margin"]))


def default_temperature(variant: RewardVariant) -> str:
    """``name=value (default)`` where ``variant`` leaves its temperature at its method's
    default and that temperature applies (``tau`` shapes ORCA's similarity and the exp
    transform, nothing under ``transform=linear``); ``""`` otherwise (set, ``auto``, or none)."""
    from seqreward.rewards.methods import METHODS, temperature_name

    name = temperature_name(variant.method)
    spec = METHODS[variant.method]
    transform = variant.options.get("transform", spec.options.get("transform"))
    if name in variant.options or (
        name == "tau" and variant.method != "orca" and transform != "exp"
    ):
        return ""
    value = spec.options.get(name)
    return f"{name}={value:.3g} (default)" if isinstance(value, int | float) else ""


def _shown(diagnosis: Diagnosis) -> dict[int, str]:
    """``{id(summary row): its options as printed}``: every option, and a default temperature
    that applies (:func:`default_temperature`) by its value."""
    shown = {}
    for row, variant in zip(diagnosis.summary, diagnosis.variants, strict=False):
        parts = [p for p in (row.get("options") or "", default_temperature(variant)) if p]
        shown[id(row)] = ", ".join(parts) or row["temperature"]
    return shown


def _evidence(s: dict) -> tuple[int, float, list[str]]:
    return s["rank"], s["margin"], [f for f in s["flags"].split(";") if f]


def format_table(diagnosis: Diagnosis, calibration: Calibration | None = None) -> str:
    """The rewards from the best to the worst (unflagged first, then by the true reference's
    rank and margin), one line each, and the verdict (:func:`verdict_lines`); with a
    ``calibration``, each reward's chance of training (column ``trains``)."""
    order = _ranked(diagnosis)
    shown = _shown(diagnosis)
    header = ["method", "options", "x scale", "rank", "margin", "near", "best other", "flags"]
    lines = [
        [
            s["method"],
            shown.get(id(s), s["temperature"]),
            "" if s["factor"] == "" else f"{s['factor']:g}",
            f"{s['rank']} of {s['ranked']}",
            f"{s['margin']:+.2f}",
            "-" if s.get("near_share", "") == "" else f"{s['near_share']:.2f}",
            s["best_other"],
            s["flags"].replace(";", ", ") or "-",
        ]
        for s in order
    ]
    if calibration is not None:
        header.append("trains")
        for line, s in zip(lines, order, strict=True):
            line.append(f"~{calibration.chance(*_evidence(s))[0]:.2f}")
    widths = [max(len(h), *(len(row[k]) for row in lines)) for k, h in enumerate(header)]
    text = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
    text += ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) for row in lines]
    return "\n".join([*text, *verdict_lines(diagnosis, calibration)])


def verdict_lines(diagnosis: Diagnosis, calibration: Calibration | None = None) -> list[str]:
    """The recommendation, a weak margin's caveat, the chance that it trains (with a
    ``calibration``) and the demo's warnings, one line each: what ``seqreward diagnose`` prints
    under its table and ``--reward auto`` says before it trains."""
    text = []
    best = diagnosis.recommendation
    if best is None:
        text.append(
            "recommendation: none - no reward ranks the true episode first without a flag; "
            "read the flags above before training any of them."
        )
    else:
        text.append(
            f"recommendation: {best['method']} at "
            f"{_shown(diagnosis).get(id(best), best['temperature'])} (the true episode first "
            f"by {best['margin']:+.2f} of the spread, no flag); demo cost scale "
            f"{diagnosis.cost_scale:.3g}"
        )
        if best["margin"] < MARGIN_TIE:
            text.append(
                f"weak: a margin under {MARGIN_TIE} ties the true episode with a failing one; no "
                "reward tells them apart at these temperatures (trim what a warning names, or "
                "widen --factors)"
            )
    if calibration is not None:
        chosen = best or _ranked(diagnosis)[0]
        which = "it" if best is not None else f"the best-ranked reward ({chosen['method']})"
        text.append(
            f"will {which} train? {calibration.describe(*_evidence(chosen))}, at "
            f"{calibration.budget}"
        )
    return text + [f"warning: {line}" for line in diagnosis.warnings]


def plot_diagnosis(diagnosis: Diagnosis, out: str | Path, title: str = "") -> Path:
    """Rewards x references: each reward's returns scaled to [0, 1] over the references (its
    lowest to its highest; the colour bar says so), the rank in each ranked cell, the true
    column outlined in red, the recommended reward's row outlined and its label in bold, each
    reward's flags beside its name, and the unranked references (probes, and policies shown
    for comparison) marked as such in their column labels and a note."""
    shown = _shown(diagnosis)
    labels = [f"{s['method']} ({shown.get(id(s), s['temperature'])})" for s in diagnosis.summary]
    refs = list(dict.fromkeys(r["reference"] for r in diagnosis.rows))
    roles = {r["reference"]: r["role"] for r in diagnosis.rows}
    true = next(r["reference"] for r in diagnosis.rows if r["role"] == "true")
    refs = [true, *(r for r in refs if r != true)]
    scaled = np.zeros((len(labels), len(refs)))
    ranks = [[""] * len(refs) for _ in labels]
    n_refs = len(refs)
    recommended = None
    for i, summary in enumerate(diagnosis.summary):
        mine = diagnosis.rows[i * n_refs : (i + 1) * n_refs]
        by_ref = {r["reference"]: r for r in mine}
        values = np.array([by_ref[name]["return"] for name in refs], dtype=float)
        span = np.nanmax(values) - np.nanmin(values) if np.isfinite(values).any() else 0.0
        scaled[i] = (values - np.nanmin(values)) / span if span > 0 else 1.0
        ranks[i] = [str(by_ref[name]["rank"]) for name in refs]
        if summary["flags"]:
            labels[i] += "  [" + summary["flags"].replace(";", ", ") + "]"
        if summary["recommended"]:
            labels[i] = "recommended: " + labels[i]
            recommended = i
    unranked = [roles[name] not in ("true", "fails") for name in refs]
    columns = [
        f"{name} (not ranked)" if off else name for name, off in zip(refs, unranked, strict=True)
    ]
    notes = "numbers: the reward's rank of each ranked reference (red: the true one)"
    if any(unranked):
        notes += "; not ranked: probes and policies shown for comparison, not scored"
    return rank_heatmap(
        scaled,
        ranks,
        labels,
        columns,
        out,
        title=title or "Which reward?",
        highlight_row=recommended,
        colorbar="return, scaled per reward (0: its lowest reference, 1: its highest)",
        note=notes,
    )


def rank_heatmap(
    scaled: np.ndarray,
    ranks: Sequence[Sequence[object]],
    row_labels: Sequence[str],
    column_labels: Sequence[str],
    out: str | Path,
    title: str,
    highlight_row: int | None = None,
    colorbar: str | None = None,
    note: str | None = None,
) -> Path:
    """Rewards x episodes, the diagnosis's and the Meta-World audit's figure: ``scaled`` (R, E)
    returns in [0, 1] as colours, ``ranks`` (R, E) written in the cells, the first column (the
    true episode) outlined in red, ``highlight_row`` outlined in orange with its label in bold,
    an optional colour bar label and a note under the axes; saved to ``out`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n_rows, n_cols = np.shape(scaled)
    width = 0.9 * n_cols + 0.06 * max(len(label) for label in row_labels) + 3.0
    fig, ax = plt.subplots(figsize=(width, 0.3 * n_rows + 2.6))
    image = ax.imshow(scaled, cmap="viridis", vmin=0, vmax=1, aspect="auto")
    for i, j in itertools.product(range(n_rows), range(n_cols)):
        color = "black" if scaled[i, j] > 0.6 else "white"
        ax.text(j, i, str(ranks[i][j]), ha="center", va="center", fontsize=7, color=color)
    ax.add_patch(plt.Rectangle((-0.5, -0.5), 1, n_rows, fill=False, lw=2, ec="red"))
    ax.set_xticks(range(n_cols), column_labels, rotation=30, ha="right", fontsize=7)
    ax.set_yticks(range(n_rows), row_labels, fontsize=7)
    if highlight_row is not None:
        ax.add_patch(
            plt.Rectangle((-0.5, highlight_row - 0.5), n_cols, 1, fill=False, lw=2, ec="orange")
        )
        ax.get_yticklabels()[highlight_row].set_fontweight("bold")
    if colorbar is not None:
        bar = fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02)
        bar.set_label(colorbar, fontsize=7)
        bar.ax.tick_params(labelsize=7)
    ax.set_title(title, fontsize=9)
    if note:
        fig.text(0.01, 0.01, note, fontsize=7, ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.04 if note else 0, 1, 1))
    save_figure(out, fig, dpi=110)
    plt.close(fig)
    return Path(out)


def write_diagnosis(diagnosis: Diagnosis, out: str | Path, title: str = "") -> list[Path]:
    """``diagnosis.csv`` (every reward x reference), ``summary.csv`` (every reward),
    ``diagnosis.png`` and, where the demo was warned about, ``warnings.txt`` (one line each)
    into ``out``, each written atomically; returns their paths."""
    out = Path(out)
    write_csv(out / "diagnosis.csv", diagnosis.rows, ROW_FIELDS)
    write_csv(out / "summary.csv", diagnosis.summary, SUMMARY_FIELDS)
    paths = [
        out / "diagnosis.csv",
        out / "summary.csv",
        plot_diagnosis(diagnosis, out / "diagnosis.png", title),
    ]
    if diagnosis.warnings:
        paths.append(
            write_text(out / "warnings.txt", "".join(f"{w}\n" for w in diagnosis.warnings))
        )
    return paths
