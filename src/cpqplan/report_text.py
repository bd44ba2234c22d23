"""The words of a run's report (`cpqplan.pipeline.RunReport`): one row per stage that ran and the
refinement's diagnosis, shared by ``summary.md``, ``report.html`` and the command line's table."""

from __future__ import annotations

from typing import Any


def stage_rows(report: Any) -> list[tuple[str, str, str]]:
    """(stage, result, seconds) of every stage that ran: summary.md's table and report.html's."""
    s = report.summary()
    plan = report.plan
    seconds = {k: f"{v:.2f}" for k, v in report.stages.items()}
    rows = [("plan", s["plan_status"] + (f": {plan.length} transitions, {s['actions']} actions" if plan else "")
             + (f", {s['approach']}" if "approach" in s else ""), seconds.get("plan", "-"))]
    if (text := refinement_text(report)) is not None:
        rows.append(("refine", text, seconds.get("refine", "-")))
    if report.first_rollout is not None:
        rows.append(("execute", rollout_text(report.first_rollout), seconds.get("execute", "-")))
    elif plan is not None and not report.simulated:
        rows.append(("execute", "not simulated: the model has no simulator", "-"))
    if report.learning is not None:
        lr = report.learning
        what = f"success at trial {lr.trials}" if lr.success else f"no success in {lr.count} trials"
        rows.append(("learn", f"{what} (best reward {lr.best_reward:.1f})", seconds.get("learn", "-")))
        rows.append(("final rollout", rollout_text(report.rollout), "-"))
    return rows


def refinement_text(report: Any) -> str | None:
    """The refinement's outcome in words, with its diagnosis: what it relaxed, whether the rates agree."""
    ref = report.refinement
    if ref is None:
        return f"failed: {report.refinement_error}" if report.refinement_error else None
    if ref.status == "infeasible":
        relaxed = ", ".join(f"{v.group.label} (by {v.slack:.3g})" for v in ref.infeasible[:10])
        return f"infeasible: the plan's numbers hold only with these constraints relaxed: {relaxed or 'none named'}"
    total = f", {ref.total_duration:.2f} s planned" if ref.total_duration is not None else ""
    rates = ("the rates agree with distance over duration" if ref.rates_consistent else
             "but the rates do not agree with distance over duration (its second stage did not hold): the "
             "durations are the first stage's")
    return f"optimal{total}; {rates}"


def rollout_text(r: Any) -> str:
    if r.success:
        return f"goal reached in {r.time_to_goal:.1f} s (peak pitch {r.peak_pitch:.0f} deg)"
    return f"failed: {r.reason} at action {r.last_action}"
