"""The whole Multi-Strategy pipeline for one problem: plan -> refine -> execute -> learn if needed -> report.

``run(model, scenario)`` plans with CP-SAT (shortest, cheapest, fewest actions; one worker, so the same
call gives the same plan), refines the plan's numbers with cvxpy, and, for a model the simulator knows (the
Negotiator: `cpqplan.robot.simulated`), executes the refined policy closed-loop in MuJoCo on the robot
(optionally perturbed); if the rollout fails, the trial-and-error learner searches the plan's ranges and the
best policy found is executed again. With ``out`` it writes a report folder:

| file | what |
|---|---|
| ``plan.json`` | the plan (the versioned plan format the validator reads) |
| ``plan.png`` | the plan's qualitative trajectory (`plan_plot`) |
| ``refinement.json`` | the refined values, durations and per-action set-points |
| ``policy.json`` | the executed policy: per action set-points, end condition, time-out |
| ``rollout.csv``, ``rollout.json``, ``rollout.png`` | the final rollout's series, record and plot |
| ``learning.json`` | the learner's trials (when it ran) |
| ``video.gif`` / ``.mp4`` / ``.png`` | a video of the final rollout, or a still of six frames (``video``) |
| ``summary.md``, ``summary.json`` | what happened at each stage, with timings, how the run was made (command,
  workers, seed, versions) and the parameters |
| ``report.html`` | all of it on one self-contained page, pictures and video inside (`report_html`) |
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .arguments import positive, whole
from .errors import ArgumentError, DataFileError
from .execute import Rollout
from .jsonfile import MAX_JSON_BYTES, read_text
from .model.problem import Problem, load_problem
from .plan import Plan
from .provenance import of_result
from .refine import Refinement, optimal_values, refine_or_reason
from .robot.executor import execute
from .robot.policy import Policy, derive_policy
from .shipped import resolve_model
from .solve import PlanResult, solve
from .status import Status
from .writing import write_json, write_text

Progress = Callable[[str, int, int], None]  # (stage, done, total)
VIDEOS = ("gif", "mp4", "png")
REPORT_FILES = ("plan.json", "plan.png", "refinement.json", "policy.json", "rollout.csv", "rollout.json",
                "rollout.png", "learning.json", *(f"video.{kind}" for kind in VIDEOS), "summary.md", "summary.json",
                "report.html")
STAGES = ("plan", "refine", "execute", "learn", "report")


@dataclass
class RunReport:
    """What each stage produced; ``stages`` holds the wall time (s) of each that ran."""

    model: str
    scenario: str | None
    problem: Problem
    result: PlanResult
    refinement: Refinement | None = None
    refinement_error: str = ""
    simulated: bool = False  # the model has a simulator: execution and learning ran
    perturbation: dict[str, float] | None = None
    first_rollout: Rollout | None = None  # the refined policy's
    rollout: Rollout | None = None  # the final one (the learnt policy's when learning ran)
    policy: Policy | None = None
    learning: Any = None  # cpqplan.learn.LearnResult
    stages: dict[str, float] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)
    video: Path | None = None  # the video or still this run recorded
    invocation: dict[str, Any] = field(default_factory=dict)  # the command line that ran it (command, arguments)

    @property
    def plan(self) -> Plan | None:
        return self.result.plan

    @property
    def status(self) -> Status:
        return self.result.status

    @property
    def success(self) -> bool | None:
        """Reached the goal on the simulated robot; None where nothing is simulated (or there is no plan)."""
        return None if self.rollout is None else self.rollout.success

    def summary(self) -> dict[str, Any]:
        plan = self.plan
        out: dict[str, Any] = {
            "format": "cpqplan.run", "files": self.files,
            "model": self.model, "scenario": self.scenario, "plan_status": self.status.value,
            "plan_length": plan.length if plan else None, "actions": len(plan.actions()) if plan else None,
            "simulated": self.simulated, "success": self.success,
            "episode_return": None if self.rollout is None else self.rollout.metrics.get("episode_return"),
            "trials": None if self.learning is None else self.learning.trials,
            "stages_s": {k: round(v, 3) for k, v in self.stages.items()},
            "provenance": {**self.invocation, **of_result(self.result.stats)}}
        if plan is not None and plan.model.name == "negotiator_step":
            from .domains.negotiator import classify

            out["approach"] = classify(plan).label
        if self.refinement is not None:
            out["refinement"] = {"status": self.refinement.status, "total_duration_s": self.refinement.total_duration,
                                 "infeasible": [v.group.label for v in self.refinement.infeasible][:10]}
        elif self.refinement_error:
            out["refinement"] = {"status": "failed", "reason": self.refinement_error}
        if self.perturbation is not None:
            out["perturbation"] = self.perturbation
        if self.first_rollout is not None:
            out["refined_policy_rollout"] = self.first_rollout.summary()
        if self.learning is not None:
            out["learning"] = self.learning.summary()
        if self.rollout is not None:
            out["rollout"] = self.rollout.summary()
        return out


def run(model: str | Path, scenario: str | None = None, *, overrides: Mapping[str, str] | None = None,
        quantitative: bool | None = None, out: str | Path | None = None, workers: int = 1, max_horizon: int = 40,
        perturbation: Any = None, learn_budget: int = 200, learn_chains: int = 4, max_time: float = 120.0,
        video: str | None = None, progress: Progress | None = None,
        invocation: Mapping[str, Any] | None = None) -> RunReport:
    """Run the pipeline (module docstring) on ``model`` (a file or a shipped model's name) and ``scenario``.

    ``perturbation`` (a `cpqplan.learn.Perturbation`, or a seed for ``sample_perturbation``) executes on a
    perturbed robot (the simulated robot is not the planner's model: what the learner is for);
    ``learn_budget`` 0 turns learning off; ``video`` is ``"gif"``, ``"mp4"`` or ``"png"`` (written to ``out``)."""
    from .plant.render import video_problem
    from .robot import simulated

    for name, value in (("workers", workers), ("max_horizon", max_horizon), ("learn_chains", learn_chains)):
        whole(name, value)
    whole("learn_budget", learn_budget, least=0)
    positive("max_time", max_time)
    if video is not None:
        why = "a video is written into the report folder: give out" if out is None else video_problem(video)
        if why:
            raise ArgumentError(why, field="video")
    tell = progress or (lambda stage, done, total: None)
    path, source = resolve_model(str(model))
    problem = load_problem(path, scenario, overrides=dict(overrides or {}), quantitative=quantitative, source=source)
    if not simulated(problem.model) and not has_plant(problem.model) and (perturbation is not None or
                                                                          video is not None):
        asked = " and ".join(n for n, v in (("perturbation", perturbation), ("video", video)) if v is not None)
        raise ArgumentError(f"{source} has no simulator, so a {asked} cannot be made (the Negotiator models "
                            "have one)", field=asked.split()[0])
    tell("plan", 0, 1)
    began = time.perf_counter()
    result = solve(problem, engine="cpsat", workers=workers, min_actions=True, gentle=True,
                   max_horizon=max_horizon)
    report = RunReport(str(model), problem.scenario, problem, result, stages={"plan": time.perf_counter() - began},
                       invocation=dict(invocation or {}))
    tell("plan", 1, 1)
    if result.plan is not None:
        _refine(report)
        if has_plant(problem.model):
            _simulate_plant(report, path.parent, perturbation=perturbation, learn_budget=learn_budget,
                            learn_chains=learn_chains, max_time=max_time, video=video, out=out, tell=tell)
        else:
            _simulate(report, perturbation=perturbation, learn_budget=learn_budget, learn_chains=learn_chains,
                      max_time=max_time, video=video, out=out, tell=tell)
    if out is not None:
        tell("report", 0, 1)
        began = time.perf_counter()
        write_report(report, Path(out))
        report.stages["report"] = time.perf_counter() - began
        tell("report", 1, 1)
    return report


def from_climb(climb: Any, *, video: Path | None = None, invocation: Mapping[str, Any] | None = None) -> RunReport:
    """A climb's report (`cpqplan.climb.ClimbReport`) as a run's, for the report page (`report_html`): the
    same plan, refinement and rollout, no learning."""
    result = PlanResult(climb.status, climb.plan, "cpsat", {"seconds": round(climb.plan_seconds, 6)})
    rollout = climb.rollout
    return RunReport(climb.problem.model.name, climb.problem.scenario, climb.problem, result,
                     refinement=climb.refinement, refinement_error=climb.refinement_error,
                     simulated=rollout is not None, first_rollout=rollout, rollout=rollout,
                     policy=rollout.policy if rollout is not None else None,
                     stages={"plan": climb.plan_seconds}, video=video, invocation=dict(invocation or {}))


def _refine(report: RunReport) -> None:
    began = time.perf_counter()
    report.refinement, report.refinement_error = refine_or_reason(report.plan, report.problem)
    report.stages["refine"] = time.perf_counter() - began


def has_plant(model: Any) -> bool:
    """Does the model declare its own simulation (a ``plant:`` section) for the generic executor?"""
    return model.spec.plant is not None


def _recording(video: str | None, out: str | Path | None) -> Path | None:
    """Where this run's video goes (None: none asked for); an earlier run's recording there is removed first, so
    only one made now stands in the report."""
    record = None if video is None or out is None else Path(out) / f"video.{video}"
    if record is not None and record.name in earlier_report_files(Path(out)):
        record.unlink()
    return record


def _simulate_plant(report: RunReport, base: Path, *, perturbation: Any, learn_budget: int, learn_chains: int,
                    max_time: float, video: str | None, out: str | Path | None, tell: Progress) -> None:
    """Execute (and learn) on the model's own plant through the generic executor (`cpqplan.execute.loop`);
    ``perturbation`` (a `PlantPerturbation`, or a seed to sample one) perturbs the plant."""
    from .execute.loop import run_plan
    from .execute.setpoints import derive_plant_policy
    from .plant import build_plant
    from .plant.perturb import sample_plant_perturbation

    plan, problem = report.plan, report.problem
    report.simulated = True
    plant = build_plant(problem.model, base=base, seed=0, scenario=problem.scenario)
    if perturbation is not None:
        p = sample_plant_perturbation(perturbation) if isinstance(perturbation, int) else perturbation
        plant.perturb(p)
        plant.reset(0)
        report.perturbation = p.as_dict()
    report.policy = derive_plant_policy(plan, plant.command_range, values=optimal_values(report.refinement),
                                        periods=plant.periods)
    record = report.video = _recording(video, out)
    tell("execute", 0, 1)
    began = time.perf_counter()
    goal_return = problem.model.spec.plant.success_return
    report.first_rollout = report.rollout = run_plan(plan, problem, plant, policy=report.policy, max_time=max_time,
                                                     success_return=goal_return, record=record)
    report.stages["execute"] = time.perf_counter() - began
    tell("execute", 1, 1)
    if not report.rollout.success and learn_budget > 0:
        from .learn.plant_learning import learn_plant

        tell("learn", 0, learn_budget)
        began = time.perf_counter()
        report.learning = learn_plant(plan, problem, base=base, policy=report.policy, budget=learn_budget,
                                      chains=learn_chains, max_time=max_time, perturbation=plant.perturbation,
                                      on_trial=lambda trial: tell("learn", trial.trial, learn_budget))
        report.stages["learn"] = time.perf_counter() - began
        report.policy = report.learning.policy()
        tell("execute", 0, 1)
        plant.reset(0)
        report.rollout = run_plan(plan, problem, plant, policy=report.policy, max_time=max_time,
                                  success_return=goal_return, record=record)
        tell("execute", 1, 1)


def _simulate(report: RunReport, *, perturbation: Any, learn_budget: int, learn_chains: int,
              max_time: float, video: str | None, out: str | Path | None, tell: Progress) -> None:
    from .robot import RobotParams, simulated

    plan, problem = report.plan, report.problem
    if not simulated(problem.model):
        return
    report.simulated = True
    report.policy = derive_policy(plan, values=optimal_values(report.refinement))
    robot = RobotParams.from_model(problem.model)
    if perturbation is not None:
        from .robot.perturb import sample_perturbation

        p = sample_perturbation(perturbation) if isinstance(perturbation, int) else perturbation
        robot, report.perturbation = p.apply(robot), p.as_dict()
    record = report.video = _recording(video, out)
    tell("execute", 0, 1)
    began = time.perf_counter()
    report.first_rollout = report.rollout = execute(plan, problem, params=robot, max_time=max_time,
                                                    policy=report.policy, record=record)
    report.stages["execute"] = time.perf_counter() - began
    tell("execute", 1, 1)
    if not report.rollout.success and learn_budget > 0:
        from .robot.learning import learn

        tell("learn", 0, learn_budget)
        began = time.perf_counter()
        report.learning = learn(plan, problem, refinement=report.refinement, values=optimal_values(report.refinement),
                                robot=robot, budget=learn_budget, chains=learn_chains, max_time=max_time,
                                on_trial=lambda trial: tell("learn", trial.trial, learn_budget))
        report.stages["learn"] = time.perf_counter() - began
        report.policy = report.learning.policy()  # the best point found, a success or not
        tell("execute", 0, 1)  # the learnt policy's rollout (and video) is the report's
        report.rollout = execute(plan, problem, params=robot, max_time=max_time, policy=report.policy, record=record)
        tell("execute", 1, 1)


def _target(t: Any) -> dict[str, Any]:
    return {"quantity": t.name, "magnitude": t.magnitude, "value": t.value}


def policy_dict(policy: Policy) -> dict[str, Any]:
    """The executed policy as JSON: per action its set-points, end condition and time bounds."""
    actions = []
    for a in policy.actions:
        record = asdict(a)
        if hasattr(a, "stages"):
            record["stages"] = [[_target(t) for t in stage] for stage in a.stages]
        else:
            record["targets"] = [_target(t) for t in a.targets]
        if hasattr(a, "arrive"):
            record["arrive"] = [{"quantity": x.name, "value": x.value} for x in a.arrive]
        actions.append({k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in record.items()})
    return {"format": "cpqplan.policy", "position": getattr(policy, "position", None),
            "speed": getattr(policy, "speed_quantity", None), "actions": actions}


def markdown(report: RunReport) -> str:
    """summary.md: the stages, how the run was made, the parameters, the pictures."""
    from .report_text import stage_rows
    from .units import shown

    s = report.summary()
    lines = [f"# {report.model}" + (f", scenario {report.problem.scenario}" if report.problem.scenario else ""), "",
             "| stage | result | time (s) |", "|---|---|---|"]
    lines += [f"| {stage} | {result} | {seconds} |" for stage, result, seconds in stage_rows(report)]
    if report.perturbation is not None:
        p = report.perturbation
        if "friction" in p:
            lines += ["", f"Robot perturbed: friction {p['friction']:+.1%}, centre of mass {100 * p['com']:+.1f} cm, "
                          f"flipper torque {p['torque']:+.1%}."]
        else:
            lines += ["", f"Plant perturbed: masses {p['mass']:+.1%}, damping {p['damping']:+.1%}, "
                          f"force limit {p['force']:+.1%}."]
    made = s["provenance"]
    lines += ["", "## How it was made", "", f"`{made.get('command', 'cpqplan.pipeline.run (a library call)')}`", "",
              f"CP-SAT workers {made.get('workers', '-')}, seed {made.get('seed', '-')}; "
              + ", ".join(f"{k} {v}" for k, v in made["versions"].items()) + "."]
    model = report.problem.model
    lines += ["", "## Parameters", "", "| parameter | value |", "|---|---|"]
    lines += [f"| {name}{' (set)' if name in model.overrides else ''} | {shown(value)} |"
              for name, value in model.parameters.items()]
    pictures = [f for f in ("plan.png", "rollout.png", *(f"video.{k}" for k in VIDEOS)) if f in report.files]
    if pictures:
        lines += ["", "## Pictures", ""] + [f"![{f}]({f})" for f in pictures]
    if report.files:
        lines += ["", "Files: " + ", ".join(f"`{f}`" for f in report.files)]
    return "\n".join(lines) + "\n"


def earlier_report_files(out: Path) -> set[str]:
    """The report files an earlier run wrote into ``out``, as its summary.json lists them; files cpqplan
    did not list there (the user's own, or an older report's) are never touched."""
    try:
        earlier = json.loads(read_text(out / "summary.json", MAX_JSON_BYTES, DataFileError))
    except (DataFileError, ValueError):
        return set()
    if not isinstance(earlier, dict) or earlier.get("format") != "cpqplan.run" or \
            not isinstance(earlier.get("files"), list):
        return set()
    return {f for f in earlier["files"] if f in REPORT_FILES}


def write_report(report: RunReport, out: Path) -> None:
    """The report folder (module docstring). Files are written only for the stages that ran."""
    from .plan_plot import plot_plan
    from .report_html import page

    earlier = earlier_report_files(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [report.video.name] if report.video is not None and report.video.exists() else []
    if report.plan is not None:
        write_json(out / "plan.json", report.plan.to_dict(report.status, report.result.stats))
        plot_plan(report.plan, out / "plan.png")
        written += ["plan.json", "plan.png"]
    if report.refinement is not None:
        write_json(out / "refinement.json", report.refinement.to_dict(), indent=1)
        written.append("refinement.json")
    if report.policy is not None:
        write_json(out / "policy.json", policy_dict(report.policy), indent=1)
        written.append("policy.json")
    if report.rollout is not None:
        report.rollout.to_csv(out / "rollout.csv")
        report.rollout.to_json(out / "rollout.json")
        report.rollout.plot(out / "rollout.png")
        written += ["rollout.csv", "rollout.json", "rollout.png"]
    if report.learning is not None:
        write_json(out / "learning.json", report.learning.sampler.state_dict(), indent=None)
        written.append("learning.json")
    report.files = [*sorted(written), "summary.md", "summary.json", "report.html"]
    for stale in sorted(earlier - set(report.files)):
        # an earlier run's report file this run did not make would contradict the new summary
        (out / stale).unlink(missing_ok=True)
    write_json(out / "summary.json", report.summary())
    write_text(out / "summary.md", markdown(report))
    write_text(out / "report.html", page(report, out))
