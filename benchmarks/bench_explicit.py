"""Time qualitative simulation and A* on every shipped model (in-process, median of repeats).

    python benchmarks/bench_explicit.py [--repeats 5] [--depth 20] [--models bathtub,heater] [--timeout 10]
        [--json out.json]

Prints one row per model and scenario: simulation time, behaviours and states generated per second,
A* time, expansions per second, plan length. The ratio column compares A* with MaxQMD to uniform-cost
search (heuristic zero) run in the same process.
"""

from __future__ import annotations

import argparse

from timing import median_time, report  # benchmarks/timing.py (the script folder is on sys.path)

import cpqplan


def run(repeats: int, depth: int, *, models: list[str] | None = None, timeout: float = 10.0,
        max_behaviours: int = 2000) -> list[dict]:
    """One row per model and scenario. A search that runs out of ``timeout`` is run once (repeating it
    would only measure the same budget again): its row gives the expansions a second within it."""
    rows = []
    for name, path in cpqplan.shipped_models().items():
        if models and name not in models:
            continue
        spec = cpqplan.load_spec(path)
        for scenario in spec.scenarios:
            t_load, problem = median_time(lambda p=path, s=scenario: cpqplan.load_problem(p, s), repeats)
            # every simulate/plan call builds its own state space, so no cached successors carry over
            t_sim, simulation = median_time(
                lambda p=problem: cpqplan.simulate(p, depth, max_behaviours=max_behaviours), repeats)

            def search(heuristic: str, p=problem):
                return cpqplan.plan(p, heuristic=heuristic, timeout=timeout)

            t_plan, result = median_time(lambda: search("max"), 1)
            if result.status.value != "TIMEOUT" and repeats > 1:
                t_plan, result = median_time(lambda: search("max"), repeats)
            t_blind, _ = median_time(lambda: search("zero"), 1 if result.status.value == "TIMEOUT" else repeats)
            rows.append({
                "model": name, "scenario": scenario, "load_ms": round(1e3 * t_load, 2),
                "sim_ms": round(1e3 * t_sim, 2), "behaviours": len(simulation.behaviours),
                "sim_states_per_s": round(simulation.states_generated / t_sim) if t_sim else None,
                "astar_ms": round(1e3 * t_plan, 2), "status": result.status.value,
                "length": result.plan.length if result.plan else None,
                "expanded": result.stats["expanded"], "generated": result.stats["generated"],
                "expansions_per_s": round(result.stats["expanded"] / t_plan) if t_plan else None,
                "astar_vs_uniform": round(t_plan / t_blind, 2) if t_blind else None,
            })
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--depth", type=int, default=20)
    parser.add_argument("--models", help="comma-separated shipped model names (default: all)")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds per A* / uniform-cost search")
    parser.add_argument("--max-behaviours", type=int, default=2000, help="simulation cap per scenario")
    parser.add_argument("--json", dest="json_out")
    args = parser.parse_args()
    models = [m.strip() for m in args.models.split(",")] if args.models else None
    unknown = sorted(set(models or ()) - set(cpqplan.shipped_models()))
    if unknown:
        parser.error(f"no shipped model {', '.join(unknown)} (choose from {', '.join(cpqplan.shipped_models())})")
    rows = run(args.repeats, args.depth, models=models, timeout=args.timeout, max_behaviours=args.max_behaviours)
    report(rows, f"explicit engine, median of {args.repeats} (simulation depth {args.depth}, searches "
           f"{args.timeout:g} s at most)", args.json_out)


if __name__ == "__main__":
    main()
