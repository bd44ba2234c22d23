"""Learner throughput: trials per second serial and through the local process executor, on the same trials.

    python benchmarks/bench_learn.py [--trials 24] [--jobs 2] [--repeats 3] [--json out.json]

Plans and refines the 10 cm climb once, then runs the same Metropolis-Hastings trial sequence (4 chains,
random starts in the plan's box, no stop at a success, a fixed seed) ``--repeats`` times serially and
``--repeats`` times with ``--jobs`` processes, in this process, and reports the median trials per second
of each and their ratio. Both give the same trials (tests/test_learn.py); only the wall time differs. The
process pool's start-up (importing MuJoCo, receiving the plan) is counted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from timing import median_time, report

from cpqplan.climb import plan_climb
from cpqplan.learn import Sampler
from cpqplan.robot import RobotParams
from cpqplan.robot.learning import RolloutEvaluator
from cpqplan.robot.perturb import sample_perturbation
from cpqplan.robot.policy_space import policy_space


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=24)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    climb = plan_climb("10", workers=1)
    space = policy_space(climb.plan, refinement=climb.refinement)
    robot = sample_perturbation(0).apply(RobotParams.from_model(climb.problem.model))

    def run(workers: int) -> list[float]:
        sampler = Sampler(space, chains=4, seed=3, start="random", stop_at_success=False)
        with RolloutEvaluator(climb.plan, climb.problem, space, robot, max_time=60.0, workers=workers) as ev:
            sampler.run(ev, args.trials)
        return sampler.rewards_history

    rows, baseline, trace = [], None, None
    for workers in (1, args.jobs):
        seconds, rewards = median_time(lambda w=workers: run(w), args.repeats)
        trace = trace or rewards
        rate = args.trials / seconds
        baseline = baseline or rate
        rows.append({"executor": "serial" if workers == 1 else f"{workers} processes", "trials": args.trials,
                     "median s": round(seconds, 2), "trials/s": round(rate, 2),
                     "vs serial": f"{rate / baseline:.2f}x", "same trials": rewards == trace})
    report(rows, "Learner throughput (10 cm plan, perturbed robot, random starts in the plan's box)", args.json)


if __name__ == "__main__":
    main()
