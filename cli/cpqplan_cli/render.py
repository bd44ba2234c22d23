"""Terminal output: rich tables for plans, actions and behaviours."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.console import Console
from rich.table import Table
from rich.tree import Tree

SHORT_STATUS = {"SOLVED_OPTIMALLY": "optimal", "SOLVED_SATISFICING": "plan", "UNSOLVABLE_PROVEN": "none (proven)",
                "UNSOLVABLE_INCOMPLETELY": "no plan", "TIMEOUT": "time-out", "MEMOUT": "out of memory",
                "UNSUPPORTED_PROBLEM": "unsupported", "INTERNAL_ERROR": "error"}
WORDS = 120  # characters of a description a table shows, cut at a word


def short_status(status: str) -> str:
    """A planner status as a table cell of at most 13 characters (the JSON keeps the full name)."""
    return SHORT_STATUS.get(status, status)


def first_sentence(text: str, limit: int = WORDS) -> str:
    """The text's first sentence, cut at a word boundary with an ellipsis if it is longer than ``limit``."""
    text = " ".join(text.split())
    end = text.find(". ")
    sentence = text if end < 0 else text[:end + 1]
    if len(sentence) <= limit:
        return sentence
    return sentence[:limit].rsplit(" ", 1)[0].rstrip(",;:") + " …"


if TYPE_CHECKING:  # the engines load pint and the model layer: not for `cpqplan --help`
    from cpqplan.engines.explicit.planner import PlanResult
    from cpqplan.engines.explicit.simulate import Simulation
    from cpqplan.plan import Plan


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
    for i, text in enumerate(plan.changes()):
        table.add_row(str(i), text)
    return table


def actions_table(plan: Plan) -> Table | None:
    actions = plan.actions()
    if not actions:
        return None
    table = Table(title="Actions (control values held over states start..end)", header_style="bold")
    table.add_column("Action", justify="right")
    table.add_column("states")
    for name in actions[0].controls:  # the numeric ranges are in the quantity's unit
        table.add_column(plan.control_heading(name), overflow="fold")
    for number, states, cells in plan.action_rows():
        table.add_row(str(number), states, *cells)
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
                  f"{sim.states_generated} states generated" + ("; stopped at the limit" if sim.truncated else ""))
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
    if shown >= max_nodes:
        console.print(f"[dim](the tree shows the first {max_nodes} states; --json lists every behaviour)[/dim]")
