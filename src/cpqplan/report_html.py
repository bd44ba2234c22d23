"""``report.html``: one self-contained page per run of the pipeline (`cpqplan.pipeline`), for a browser.

Everything is inside the page: the command and the versions that made it, the parameters, the plan as a
timeline of its qualitative states and its actions, the refinement and its diagnosis, the rollout's figures,
the pictures (the plan's and the rollout's plots, the video or still, the learner's curve) as ``data:`` URIs.
Nothing refers to the network or to another file, so the page can be mailed or archived on its own. The
template is ``templates/report.html.j2`` (Jinja2, every value escaped).
"""

from __future__ import annotations

import base64
import io
import itertools
from pathlib import Path
from typing import Any

MIME = {".png": "image/png", ".gif": "image/gif", ".mp4": "video/mp4"}


def data_uri(path: Path) -> str | None:
    """The file as a ``data:`` URI, or None where it was not written."""
    if not path.exists():
        return None
    return f"data:{MIME[path.suffix.lower()]};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def learning_curve(history: list[float]) -> str | None:
    """The learner's best reward so far against trial, as a PNG ``data:`` URI (None without trials)."""
    if not history:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = list(itertools.accumulate(history, max))
    fig, ax = plt.subplots(figsize=(6, 2.8))
    ax.plot(range(1, len(curve) + 1), curve, color="tab:green")
    ax.set_xlabel("trial")
    ax.set_ylabel("best reward so far")
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def context(report: Any, out: Path) -> dict[str, Any]:
    """What the template shows, from the report and the files already written into ``out``."""
    from .report_text import refinement_text, stage_rows
    from .units import shown

    made = report.summary()["provenance"]
    settings = [("workers", made.get("workers", "-")), ("seed", made.get("seed", "-")),
                *((f"{name} version", v) for name, v in made["versions"].items())]
    plan = report.plan
    model = report.problem.model
    parameters = [(name, shown(value), name in model.overrides) for name, value in model.parameters.items()]
    rollout = [(k, v) for k, v in report.rollout.summary().items()] if report.rollout is not None else []
    video = report.video if report.video is not None and report.video.exists() else None
    learning = None
    if report.learning is not None:
        lr = report.learning
        learning = (f"success at trial {lr.trials}" if lr.success else f"no success in {lr.count} trials") + \
            f" (best reward {lr.best_reward:.1f}, {lr.evaluations} rollouts, {lr.wall_time:.1f} s)"
    success = bool(report.success) if report.simulated else report.status.solved
    verdict = ("goal reached" if report.success else "goal not reached") if report.simulated else \
        ("planned" if report.status.solved else report.status.value)
    return {
        "title": report.model + (f", scenario {report.problem.scenario}" if report.problem.scenario else ""),
        "success": success, "verdict": verdict,
        "command": made.get("command", "cpqplan.pipeline.run (a library call)"), "settings": settings,
        "stages": stage_rows(report), "parameters": parameters,
        "states": list(enumerate(plan.changes())) if plan is not None else [],
        "controls": [plan.control_heading(n) for n in plan.actions()[0].controls] if plan and plan.actions() else [],
        "actions": [{"number": n, "states": s, "cells": c} for n, s, c in plan.action_rows()] if plan else [],
        "refinement": refinement_text(report), "rollout": rollout, "learning": learning,
        "video_kind": video.suffix.lstrip(".").lower() if video is not None else None,
        "images": {"plan": data_uri(out / "plan.png"), "rollout": data_uri(out / "rollout.png"),
                   "video": data_uri(video) if video is not None else None,
                   "learning": learning_curve(report.learning.history) if report.learning is not None else None},
    }


def page(report: Any, out: Path) -> str:
    """The HTML of the report (module docstring), from the files already written into ``out``."""
    from jinja2 import Environment, PackageLoader, select_autoescape

    env = Environment(loader=PackageLoader("cpqplan", "templates"), autoescape=select_autoescape(["html", "j2"]))
    return env.get_template("report.html.j2").render(**context(report, out))
