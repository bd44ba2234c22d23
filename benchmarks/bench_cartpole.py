"""The cart-pole's plans on dm_control's own physics: what the generic executor achieves, and why.

    MUJOCO_GL=osmesa python benchmarks/bench_cartpole.py [--seeds 5] [--step 1] [--out docs/results]

1. plans: ``swingup`` at the MJCF's gear and at 12 N, ``balance``: status, transitions, pushes (maximal runs
   of the force on one side of zero, from a turning point), one CP-SAT worker;
2. rollouts: each plan's derived policy (set-points from its witnesses, the feedback holds the model gives)
   through ``cpqplan.execute.run_plan`` on the scenario's suite task, initial states of seeds 0..``--seeds``-1:
   success, the reason the run ended, the action it was in, the suite's episode return, peaks of |x|, |phi|;
3. pushes: the swing-up plan with every combination of its pushes' magnitudes from ``--step`` N to the force
   limit in steps of ``--step`` N (the signs are the plan's, every other part of the policy the derived one):
   how many reach the upright band, how many keep the cart off the rail's end stops, the best returns. The
   plan holds each push for a half swing, from one turning point to the next; this is the whole space a
   learner searches with the plan, and the measurement of whether the rail admits it.

Writes docs/results/cartpole-YYYY-MM-DD.json with the rows, the machine, the versions and the commit.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from timing import ROOT, provenance, report, write_record

import cpqplan
from cpqplan.execute import run_plan
from cpqplan.execute.abstraction import numeric_landmarks
from cpqplan.execute.setpoints import PlantPolicy, derive_plant_policy
from cpqplan.plant import build_plant
from cpqplan.shipped import shipped_model

MODEL = shipped_model("cartpole")
EPISODE_TIME = 12.0  # s, more than the suite's 1000 ticks of 10 ms


def pushes(plan: cpqplan.Plan, policy: PlantPolicy) -> list[list[int]]:
    """The policy's actions grouped into pushes: maximal runs of actions whose force is on one side of zero."""
    out: list[list[int]] = []
    side = 0
    for i, act in enumerate(policy.actions):
        f = act.setpoints["F"]
        s = (f > 0) - (f < 0)
        if s and s == side:
            out[-1].append(i)
        elif s:
            out.append([i])
        side = s
    return out


def section_plans() -> tuple[list[dict[str, Any]], dict[str, Any]]:
    rows, solved = [], {}
    for scenario, gear in (("swingup", None), ("swingup", "12 N"), ("balance", None)):
        problem = cpqplan.load_problem(MODEL, scenario, overrides={"gear": gear} if gear else None)
        began = time.perf_counter()
        result = cpqplan.solve(problem, workers=1)
        seconds = time.perf_counter() - began
        policy = derive_plant_policy(result.plan, lambda c: (-10.0, 10.0))
        rows.append({"scenario": scenario, "gear": gear or "10 N", "status": result.status.name,
                     "transitions": result.plan.length, "pushes": len(pushes(result.plan, policy)),
                     "solve_s": round(seconds, 2)})
        if gear is None:
            solved[scenario] = (problem, result.plan)
    return rows, solved


def rollout(problem: cpqplan.Problem, plan: cpqplan.Plan, seed: int,
            change: dict[int, float] | None = None) -> dict[str, Any]:
    plant = build_plant(problem.model, seed=seed, scenario=problem.scenario)
    policy = derive_plant_policy(plan, plant.command_range, periods=plant.periods)
    if change:
        acts = list(policy.actions)
        for i, force in change.items():
            acts[i] = replace(acts[i], setpoints={"F": force})
        policy = replace(policy, actions=acts)
    run = run_plan(plan, problem, plant, policy=policy, max_time=EPISODE_TIME,
                   success_return=problem.model.spec.plant.success_return)
    band = numeric_landmarks(problem.model)["phi"][2]  # band_r
    phi = [abs(p) for p in run.series["phi"]]
    return {"success": bool(run.success), "reason": run.reason, "action": run.last_action,
            "episode_return": round(float(run.metrics.get("episode_return", 0.0)), 1),
            "max_abs_x_m": round(max(abs(x) for x in run.series["x"]), 3), "max_abs_phi_rad": round(max(phi), 3),
            "reached_band": bool(max(phi) >= band), "off_the_stops": "(x =" not in run.reason}


def section_rollouts(solved: dict[str, Any], seeds: int) -> list[dict[str, Any]]:
    return [{"scenario": name, "seed": seed, **rollout(problem, plan, seed)}
            for name, (problem, plan) in solved.items() for seed in range(seeds)]


def section_pushes(problem: cpqplan.Problem, plan: cpqplan.Plan, step: float) -> dict[str, Any]:
    derived = derive_plant_policy(plan, lambda c: (-10.0, 10.0))
    groups = pushes(plan, derived)
    signs = [math.copysign(1.0, derived.actions[g[0]].setpoints["F"]) for g in groups]
    levels = [round(step * k, 6) for k in range(1, int(10.0 / step + 1e-9) + 1)]
    runs = []
    for mags in itertools.product(levels, repeat=len(groups)):
        change = {i: sign * m for g, sign, m in zip(groups, signs, mags, strict=True) for i in g}
        runs.append({"forces_N": [s * m for s, m in zip(signs, mags, strict=True)],
                     **rollout(problem, plan, 0, change)})
    best = sorted(runs, key=lambda r: -r["episode_return"])
    return {"combinations": len(runs), "reached_band": sum(r["reached_band"] for r in runs),
            "off_the_stops": sum(r["off_the_stops"] for r in runs),
            "band_and_off_the_stops": sum(r["reached_band"] and r["off_the_stops"] for r in runs),
            "successes": sum(r["success"] for r in runs), "best": best[:5],
            "best_off_the_stops": [r for r in best if r["off_the_stops"]][:5]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--step", type=float, default=1.0, help="N between the push magnitudes tried")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results")
    args = parser.parse_args()
    plans, solved = section_plans()
    record: dict[str, Any] = {**provenance(), "seeds": args.seeds, "step_N": args.step, "plans": plans,
                              "rollouts": section_rollouts(solved, args.seeds)}
    record["pushes"] = section_pushes(*solved["swingup"], args.step)
    report(plans, "1. plans (one worker)")
    report(record["rollouts"], "2. derived policies on the suite's physics")
    summary = {k: v for k, v in record["pushes"].items() if not isinstance(v, list)}
    report([summary], "3. the swing-up's push magnitudes")
    report(record["pushes"]["best"], "3. best returns")
    write_record(args.out, "cartpole", record)


if __name__ == "__main__":
    main()
