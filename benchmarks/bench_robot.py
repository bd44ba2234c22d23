"""The simulated Negotiator's speed: real-time factor of bare mj_step, and of mj_step + observe() every tick.

Three situations, each ``--seconds`` of simulated time from a fresh MjData, median over ``--repeats``: driving
on flat ground, turning in place (the contact-heaviest case), and the open-loop 10 cm climb. The executor
calls observe() every tick, so the second figure is what closed-loop execution can reach. Target: >= 50x real
time for bare stepping (a planar prototype ran at 58x).

    python benchmarks/bench_robot.py [--repeats 5] [--seconds 5] [--json out.json]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import mujoco
from timing import median_time, report  # benchmarks/timing.py (the script folder is on sys.path)

from cpqplan.robot import Command, Drive, Pose, RobotParams, build_world, observe

SITUATIONS: dict[str, tuple[dict, Pose, Command]] = {
    "drive (flat)": ({}, Pose(x=0.0, theta_f=35.0), Command.drive(10.0)),
    "turn in place": ({}, Pose(x=0.0, theta_f=40.0), Command.drive(0.0, turn=25.0)),
    "climb 10 cm": ({"h_step": 0.10}, Pose(x=0.6, theta_f=35.0), Command.drive(10.0)),
}


def _runner(situation: str, seconds: float, with_observe: bool) -> Callable[[], int]:
    overrides, pose, command = SITUATIONS[situation]
    params = RobotParams(**overrides)
    world = build_world(params, pose)
    model = world.model
    steps = round(seconds / model.opt.timestep)

    def run() -> int:
        data = world.data()
        Drive(world).apply(data, command)
        if with_observe:
            for _ in range(steps):
                mujoco.mj_step(model, data)
                observe(model, data, params)
        else:
            for _ in range(steps):
                mujoco.mj_step(model, data)
        return data.ncon

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--json", dest="json_out", help="write the rows as JSON here")
    args = parser.parse_args()
    rows = []
    for situation in SITUATIONS:
        row: dict[str, object] = {"situation": situation}
        for label, with_observe in (("mj_step", False), ("+observe", True)):
            wall, ncon = median_time(_runner(situation, args.seconds, with_observe), args.repeats)
            row[f"{label} xRT"] = round(args.seconds / wall, 1)
        # per tick: timestep / rtf; observe's cost is the difference
        tick = RobotParams().timestep
        bare, both = row["mj_step xRT"], row["+observe xRT"]
        row["observe us/tick"] = round(1e6 * (tick / both - tick / bare), 1)  # type: ignore[operator]
        row["contacts at end"] = ncon
        rows.append(row)
    report(rows, f"Simulated Negotiator, {args.seconds:g} s simulated, median of {args.repeats} "
           f"(time step 2 ms; target >= 50x for bare stepping)", args.json_out)


if __name__ == "__main__":
    main()
