"""Terminal output: rich tables for plans, actions and behaviours."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table
from rich.tree import Tree

from cpqplan.engines.explicit.planner import PlanResult
from cpqplan.engines.explicit.simulate import Simulation
from cpqplan.plan import Plan


def _fmt(value: float | None) -> str:
    return "?" if value is None else f"{value:g}"


WIDE = 10  # more quantities than this: show each state's changes instead of every value


def plan_table(plan: Plan, title: str = "") -> Table:
    qs = plan.model.quantities
    if len(qs) > WIDE:
        return changes_table(plan, title)
    table = Table(title=title or None, header_style="bold")
    table.add_column("#", justify="right")
    for q in qs:
        table.add_column(q.name + (" (c)" if q.control else ""), style="cyan" if q.control else None,
                         overflow="fold")
    for i in range(len(plan.states)):
        table.add_row(str(i), *(plan.label(i, q.index) for q in qs))
    return table


def changes_table(plan: Plan, title: str = "") -> Table:
    """A compact plan: state 0 in full, then only the quantities whose value changed."""
    table = Table(title=title or None, header_style="bold")
    table.add_column("#", justify="right")
    table.add_column("values (state 0) / changes", overflow="fold")
    for i in range(len(plan.states)):
        shown = [q for q in plan.model.quantities if i == 0 or plan.states[i][q.index] != plan.states[i - 1][q.index]]
        table.add_row(str(i), ", ".join(f"{q.name}={plan.label(i, q.index)}" for q in shown))
    return table


def actions_table(plan: Plan) -> Table | None:
    actions = plan.actions()
    if not actions:
        return None
    table = Table(title="Actions (control values held over states start..end)", header_style="bold")
    table.add_column("Action", justify="right")
    table.add_column("states")
    names = list(actions[0].controls)
    for name in names:
        table.add_column(name)
    for a in actions:
        cells = []
        for name in names:
            lo, hi = a.ranges.get(name, (None, None))
            rng = f"  [{_fmt(lo)}, {_fmt(hi)}]" if (lo, hi) != (None, None) else ""
            cells.append(a.controls[name] + rng)
        table.add_row(str(a.number), f"{a.start}..{a.end}", *cells)
    return table


def print_result(console: Console, result: PlanResult) -> None:
    stats = result.stats
    if "expanded" in stats:
        detail = f"expanded {stats['expanded']}  generated {stats['generated']}"
    else:
        tried = ", ".join(str(h["horizon"]) for h in stats.get("horizons") or []) or str(stats.get("horizon", "-"))
        tried = "-" if tried == "None" else tried
        counts = "".join(f"  {k} {stats[k]}" for k in ("branches", "conflicts") if stats.get(k) is not None)
        detail = f"horizons {tried}{counts}"
        parts = stats.get("objective", {})
        if len(parts) > 1:
            detail += "  objective " + ", ".join(f"{k} {v}" for k, v in parts.items())
    console.print(f"[bold]{result.status.value}[/bold]  engine {result.engine}  {detail}  "
                  f"{stats.get('seconds', 0):.3f} s", highlight=False)
    if result.reason:
        console.print(result.reason)
    if result.plan is None:
        return
    plan = result.plan
    steps = f" ({plan.time_steps} time-point steps)" if plan.time_steps is not None else ""
    console.print(plan_table(plan, f"Plan: {plan.length} transitions{steps}"))
    actions = actions_table(plan)
    if actions is not None:
        console.print(actions)


def print_simulation(console: Console, sim: Simulation, max_nodes: int = 400) -> None:
    counts = ", ".join(f"{n} {end}" for end, n in sorted(sim.counts().items()))
    console.print(f"[bold]{len(sim.behaviours)} behaviour(s)[/bold] ({counts}); "
                  f"{sim.states_generated} states generated" + ("; TRUNCATED" if sim.truncated else ""))
    if not sim.behaviours:
        return
    model = sim.behaviours[0].plan.model
    tree = Tree("behaviours")
    branches: dict[tuple, Tree] = {}
    shown = 0
    for number, b in enumerate(sim.behaviours, 1):
        parent, key = tree, ()
        for i, state in enumerate(b.plan.states):
            key = (*key, state)
            if key not in branches:
                if shown >= max_nodes:
                    break
                text = ", ".join(f"{q.name}={b.plan.label(i, q.index)}" for q in model.quantities)
                branches[key] = parent.add(f"[dim]{i}[/dim] {text}")
                shown += 1
            parent = branches[key]
        parent.add(f"[bold]behaviour {number}: {b.end}[/bold] after {b.plan.length} transitions")
    console.print(tree)
