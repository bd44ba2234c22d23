"""The record of one closed-loop execution: outcome, timing, observed vs planned states, time series, peaks."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..writing import atomic, save_figure, write_text

Panel = tuple[str, list[tuple[str, str]], list[tuple[str, str]]]  # (y label, [(series, legend)], [(reference, label)])
MAX_PANELS = 8


@dataclass
class Impact:
    """A landing: a base contact began; ``speed`` is P's peak downward speed just before it (m/s)."""

    t: float
    contact: str
    speed: float
    pitch_rate: float  # deg/s, peak |pitch rate| just before it


@dataclass
class Rollout:
    """What happened when a plan was executed on the simulated robot."""

    success: bool
    reason: str
    duration: float  # s, simulated
    time_to_goal: float | None  # s, simulated; None unless success
    switches: list[tuple[int, float]]  # (action number, simulated time it started)
    plan_states: list[dict[str, str]]  # the plan's states, labels per quantity
    observed_states: list[tuple[float, dict[str, str]]]  # (time entered, labels): consecutive duplicates merged
    series: dict[str, np.ndarray]  # every quantity (model units) and more, one value per control tick
    impacts: list[Impact] = field(default_factory=list)
    peak_pitch: float = 0.0  # deg, max |theta_b|
    peak_roll: float = 0.0  # deg
    peak_drop_speed: float = 0.0  # m/s, max downward speed of P over the whole rollout
    wall_time: float = 0.0  # s
    references: dict[str, float] = field(default_factory=dict)  # x_step, h_step, x_goal (cm)
    last_action: int = 0
    skills: list[str] = field(default_factory=list)  # skill names, index = series["skill"]
    policy: Any = None  # the executed policy: the set-points the plant was commanded
    metrics: dict[str, Any] = field(default_factory=dict)  # the executor's and plant's figures (peaks, a return)
    panels: Sequence[Panel] = ()  # what `plot` draws (the executor's choice; default: every recorded quantity)

    @property
    def peak_impact(self) -> float:
        """Max downward speed of P when it lands (m/s): the largest landing impact."""
        return max((i.speed for i in self.impacts), default=0.0)

    @property
    def realtime_factor(self) -> float:
        return self.duration / self.wall_time if self.wall_time > 0 else math.inf

    def summary(self) -> dict[str, Any]:
        return {
            "success": self.success, "reason": self.reason, "duration_s": round(self.duration, 3),
            "time_to_goal_s": None if self.time_to_goal is None else round(self.time_to_goal, 3),
            "last_action": self.last_action, **self.metrics, "wall_time_s": round(self.wall_time, 3),
            "realtime_factor": round(self.realtime_factor, 1),
        }

    # --- files ------------------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        """The time series, one row per control tick."""
        path = Path(path)
        keys = list(self.series)
        with atomic(path) as tmp, tmp.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(keys)
            for row in zip(*(self.series[k] for k in keys), strict=True):
                writer.writerow([f"{x:.6g}" for x in row])
        return path

    def to_json(self, path: str | Path) -> Path:
        """Everything but the time series (use `to_csv` for it)."""
        path = Path(path)
        data = {
            **self.summary(),
            "switches": [{"action": a, "t": round(t, 3)} for a, t in self.switches],
            "impacts": [{"t": round(i.t, 3), "contact": i.contact, "speed_m_s": round(i.speed, 4),
                         "pitch_rate_deg_s": round(i.pitch_rate, 1)} for i in self.impacts],
            "references": self.references,
            "plan_states": self.plan_states,
            "observed_states": [{"t": round(t, 3), "state": s} for t, s in self.observed_states],
        }
        return write_text(path, json.dumps(data, indent=1))

    def plot(self, path: str | Path) -> Path:
        """The ``panels`` (default: one per recorded quantity) against time; action starts as vertical lines."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        path = Path(path)
        s, ref = self.series, self.references
        t = s["t"]
        panels = self.panels or [(k, [(k, k)], []) for k in s if k not in ("t", "action", "skill")][:MAX_PANELS]
        fig, axes = plt.subplots(len(panels), 1, figsize=(10, 2.5 * len(panels)), sharex=True, squeeze=False)
        axes = axes[:, 0]
        for ax, (label, lines, hlines) in zip(axes, panels, strict=True):
            for key, name in lines:
                if key in s:
                    ax.plot(t, s[key], label=name)
            for key, name in hlines:
                if key in ref:
                    ax.axhline(ref[key], color="grey", ls="--", lw=0.8)
                    ax.text(t[0], ref[key], name, fontsize=7, color="grey", va="bottom")
            for number, ts in self.switches:
                ax.axvline(ts, color="k", lw=0.4, alpha=0.5)
                if ax is axes[0]:
                    ax.text(ts, ax.get_ylim()[1], str(number), fontsize=6, va="top")
            ax.set_ylabel(label)
            ax.legend(loc="best", fontsize=7)
            ax.grid(alpha=0.3)
        axes[-1].set_xlabel("t (s)")
        outcome = "success" if self.success else f"failed: {self.reason}"
        figures = ", ".join(f"{k.replace('_', ' ')} {v:g}" for k, v in self.metrics.items())
        axes[0].set_title(f"{outcome}; {figures}" if figures else outcome)
        fig.tight_layout()
        return save_figure(fig, path, dpi=90)
