"""A plan's qualitative trajectory as a picture: one strip per quantity, the magnitude (landmarks and the
intervals between them) against the state, with each state's direction marked (▲ inc, ▼ dec, ● std).

Controls are drawn in orange, the other quantities in blue; a dotted line marks where a new action begins.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .plan import Plan
from .writing import save_figure

MARKERS = {1: "^", -1: "v", 0: "o"}


def plot_plan(plan: Plan, path: str | Path, *, quantities: Sequence[str] | None = None, title: str = "") -> Path:
    """Write the plot of ``plan`` (PNG, or any format matplotlib knows from the suffix) and return the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model = plan.model
    names = list(quantities) if quantities else [q.name for q in model.quantities]
    unknown = [n for n in names if n not in model.index]
    if unknown:
        raise ValueError(f"unknown quantities: {', '.join(unknown)}")
    controls = set(model.controls)
    xs = list(range(len(plan.states)))
    fig, axes = plt.subplots(len(names), 1, figsize=(max(6.0, 0.45 * len(xs) + 3), 0.95 * len(names) + 0.9),
                             sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names, strict=True):
        k = model.index[name]
        q = model.quantities[k]
        mags = [s[k][0] for s in plan.states]
        colour = "tab:orange" if k in controls else "tab:blue"
        ax.step(xs, mags, where="post", color=colour, linewidth=1.2, alpha=0.6)
        for x, (m, d) in zip(xs, (s[k] for s in plan.states), strict=True):
            ax.scatter([x], [m], marker=MARKERS[d], color=colour, s=22, zorder=3)
        lo, hi = min(mags), max(mags)
        ticks = range(max(lo - 1, 0) & ~1, min(hi + 2, q.top + 1), 2)  # the landmarks around the path
        ax.set_yticks(list(ticks), [q.landmarks[t // 2] for t in ticks], fontsize=7)
        ax.set_ylim(max(lo - 1.5, -0.5), min(hi + 1.5, q.top + 0.5))
        ax.grid(axis="y", color="0.9", linewidth=0.6)
        ax.set_ylabel(name, rotation=0, ha="right", va="center", fontsize=8, color=colour)
    axes[-1, 0].set_xlabel("plan state")
    axes[-1, 0].set_xticks(xs)
    for a in plan.actions():
        for ax in axes[:, 0]:
            ax.axvline(a.start - 0.5, color="0.75", linewidth=0.6, linestyle=":")
    fig.suptitle(title or f"{model.name}: {plan.length} transitions, {len(plan.actions())} actions "
                 "(▲ inc ▼ dec ● std; dotted: a new action)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110)
