"""Convert ASPQSIM's fact files (``db_NAME.lp`` + ``goals_NAME.lp``) into a cpqplan model.

Facts understood: ``qvar``, ``landmark``, ``adjacent_landmark``, ``landmark_value``, ``control``,
``discrete``, ``rule(Id, Group, C)`` with C one of ``mplus mminus sum mult deriv const const_any qnull``,
``correspond``, ``correspond_sum``, ``correspond_mult``, ``precond`` (``true``, ``bound`` with
inclusive ``i`` / exclusive ``e`` ends, ``equal``, and the combinations ``and``, ``or``, ``neg``),
``init`` and ``goal``. ``qnull`` (a constraint that can never hold) becomes a forbidden region. The
model plans with ``kuipers`` semantics, qualitatively by default (ASPQSIM's default mode); its
landmark values are kept, so ``--quantitative`` switches the numeric layer on.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from pathlib import Path
from typing import Any

from lark import Lark, Transformer, Tree, UnexpectedInput, v_args

from ..errors import ModelError
from ..jsonfile import MAX_NESTING, read_text, too_deep
from ..model.loader import MAX_MODEL_BYTES
from ..model.spec import Constraint, Forbidden, Model, Options, Quantity, Rule, Scenario

GRAMMAR = r"""
start: fact*
fact: term "."
?term: compound | ATOM | NUMBER
compound: ATOM "(" term ("," term)* ")"
ATOM: /[a-z][A-Za-z0-9_]*/
NUMBER: /-?\d+(\.\d+)?/
COMMENT: /%[^\n]*/
DIRECTIVE: /#[^\n]*/
%ignore COMMENT
%ignore DIRECTIVE
%import common.WS
%ignore WS
"""


@dataclass(frozen=True)
class Term:
    name: str
    args: tuple[Any, ...] = ()

    def __str__(self) -> str:
        return self.name if not self.args else f"{self.name}({', '.join(map(str, self.args))})"


class _ToTerms(Transformer):
    def start(self, items):
        return items

    @v_args(meta=True)
    def fact(self, meta, items):
        term = items[0]
        return (term if isinstance(term, Term) else Term(str(term)), meta.line)

    def compound(self, items):
        return Term(items[0].name, tuple(items[1:]))

    def ATOM(self, token):
        return Term(str(token))

    def NUMBER(self, token):
        text = str(token)
        return float(text) if "." in text else int(text)


@cache
def _parser() -> Lark:
    return Lark(GRAMMAR, parser="lalr", propagate_positions=True)


def read_facts(path: Path) -> list[tuple[Term, int | None]]:
    text = read_text(path, MAX_MODEL_BYTES, ModelError)
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise ModelError("cannot parse the ASPQSIM facts", source=str(path),
                         field=f"line {exc.line}, column {exc.column}") from exc
    if _depth(tree) > MAX_NESTING:  # the transformer, Term's str and hash all recurse
        raise too_deep(ModelError, str(path))
    return _ToTerms().transform(tree)


def _depth(tree: Tree) -> int:
    """How deep the parse tree nests (measured without recursion)."""
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in node.children if isinstance(child, Tree))
    return deepest


KNOWN = {"qvar": 1, "landmark": 2, "adjacent_landmark": 3, "landmark_value": 3, "control": 1, "discrete": 1,
         "rule": 3, "correspond": 3, "correspond_sum": 4, "correspond_mult": 4, "precond": None,
         "init": 3, "goal": 3}
CONSTRAINTS = {"mplus": ("M+", 2), "mminus": ("M-", 2), "sum": ("sum", 3), "mult": ("mult", 3),
               "deriv": ("deriv", 2), "const": ("constant", (1, 2)), "const_any": ("constant", 1)}


def _atom(value: Any) -> str:
    if isinstance(value, Term) and not value.args:
        return value.name
    raise ValueError(f"expected a name, got {value}")


def _mag(value: Any) -> str:
    """land(L) -> 'L'; interval(A, B) -> 'A..B'."""
    if isinstance(value, Term) and value.name == "land" and len(value.args) == 1:
        return _atom(value.args[0])
    if isinstance(value, Term) and value.name == "interval" and len(value.args) == 2:
        return f"{_atom(value.args[0])}..{_atom(value.args[1])}"
    raise ValueError(f"expected land(L) or interval(A, B), got {value}")


class _Importer:
    def __init__(self, db: Path, goals: Path) -> None:
        self.facts: dict[str, list[tuple[Term, str]]] = defaultdict(list)
        for path in (db, goals):
            for term, line in read_facts(path):
                where = f"line {line}" if line else "fact"
                if term.name not in KNOWN:
                    raise ModelError(f"unknown fact {term}", source=str(path), field=where)
                arity = KNOWN[term.name]
                if arity is not None and len(term.args) != arity:
                    raise ModelError(f"{term.name} takes {arity} arguments: {term}", source=str(path), field=where)
                self.facts[term.name].append((term, f"{path.name} {where}"))
        self.name = db.stem.removeprefix("db_")

    def fail(self, where: str, reason: str) -> ModelError:
        return ModelError(reason, source=where)

    def quantities(self) -> dict[str, Quantity]:
        landmarks: dict[str, list[str]] = defaultdict(list)
        for term, _ in self.facts["landmark"]:
            landmarks[_atom(term.args[0])].append(_atom(term.args[1]))
        nxt: dict[str, dict[str, str]] = defaultdict(dict)
        for term, _ in self.facts["adjacent_landmark"]:
            q, a, b = (_atom(x) for x in term.args)
            nxt[q][a] = b
        values: dict[tuple[str, str], float] = {}
        for term, where in self.facts["landmark_value"]:
            q, lm = _atom(term.args[0]), _atom(term.args[1])
            if not isinstance(term.args[2], int | float):
                raise self.fail(where, f"landmark_value needs a number: {term}")
            values[(q, lm)] = term.args[2]
        controls = {_atom(t.args[0]) for t, _ in self.facts["control"]}
        discrete = {_atom(t.args[0]) for t, _ in self.facts["discrete"]}
        out = {}
        for term, where in self.facts["qvar"]:
            q = _atom(term.args[0])
            names = landmarks.get(q, [])
            if len(names) < 2:
                raise self.fail(where, f"quantity {q!r} needs at least two landmarks")
            firsts = [n for n in names if n not in nxt[q].values()]
            if len(firsts) != 1:
                raise self.fail(where, f"the adjacent_landmark facts of {q!r} do not order its landmarks")
            order = [firsts[0]]
            while order[-1] in nxt[q]:
                order.append(nxt[q][order[-1]])
            if sorted(order) != sorted(names):
                raise self.fail(where, f"the adjacent_landmark facts of {q!r} do not chain all its landmarks")
            known = [values[(q, n)] for n in order if (q, n) in values]
            lms = [{n: values[(q, n)]} if (q, n) in values else n for n in order]
            out[q] = Quantity(name=q, landmarks=lms, unit="1", resolution=_resolution(known),
                              control=q in controls, discrete=q in discrete)
        return out

    def preconditions(self):
        """A function from a precondition group's name to its condition text."""
        parts: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
        for term, where in self.facts["precond"]:
            if len(term.args) < 2:
                raise self.fail(where, f"cannot read {term}")
            group, kind = _atom(term.args[0]), _atom(term.args[1])
            args = term.args[2:]
            try:
                if kind == "true" and not args:
                    parts[group]["atoms"].append("true")
                elif kind == "bound" and len(args) == 5:
                    q, lo_kind, lo, hi_kind, hi = (_atom(a) for a in args)
                    parts[group]["atoms"].append(
                        f"{q} in {'[' if lo_kind == 'i' else '('}{lo}, {hi}{']' if hi_kind == 'i' else ')'}")
                elif kind == "equal" and len(args) == 2:
                    mag = _mag(args[1])
                    q = _atom(args[0])
                    if ".." in mag:
                        a, b = mag.split("..")
                        parts[group]["atoms"].append(f"{q} in ({a}, {b})")
                    else:
                        parts[group]["atoms"].append(f"{q} = {mag}")
                elif kind in ("and", "or", "neg") and len(args) == 1:
                    parts[group][kind].append(_atom(args[0]))
                else:
                    raise ValueError(f"unsupported precondition {term}")
            except ValueError as exc:
                raise self.fail(where, str(exc)) from exc

        @cache
        def text(group: str, depth: int = 0) -> str:
            if group not in parts or depth > 50:
                raise ValueError(f"precondition {group!r} is not defined (or is cyclic)")
            p = parts[group]
            options = list(p["atoms"])
            if p["and"]:
                options.append(" and ".join(f"({text(g, depth + 1)})" for g in p["and"]))
            options += [f"({text(g, depth + 1)})" for g in p["or"]]
            options += [f"not ({text(g, depth + 1)})" for g in p["neg"]]
            return options[0] if len(options) == 1 else " or ".join(f"({o})" for o in options)

        return text

    def rules(self) -> tuple[list[Rule], list[Forbidden]]:
        resolve = self.preconditions()
        corr: dict[str, list[tuple[str, ...]]] = defaultdict(list)
        for kind in ("correspond", "correspond_sum", "correspond_mult"):
            for term, where in self.facts[kind]:
                try:
                    tup = tuple(_mag(a) for a in term.args[1:])
                except ValueError as exc:
                    raise self.fail(where, str(exc)) from exc
                key = _atom(term.args[0])
                if tup not in corr[key]:
                    corr[key].append(tup)
        rules, forbidden = [], []
        for term, where in self.facts["rule"]:
            rid, group, con = _atom(term.args[0]), _atom(term.args[1]), term.args[2]
            try:
                when = resolve(group)
            except ValueError as exc:
                raise self.fail(where, str(exc)) from exc
            if isinstance(con, Term) and con.name == "qnull" and not con.args:
                forbidden.append(Forbidden(name=rid, when=when))
                continue
            if not isinstance(con, Term) or con.name not in CONSTRAINTS:
                raise self.fail(where, f"unsupported constraint {con}")
            kind, arity = CONSTRAINTS[con.name]
            arities = arity if isinstance(arity, tuple) else (arity,)
            if len(con.args) not in arities:
                raise self.fail(where, f"{con.name} takes {arity} arguments: {con}")
            try:
                args = [_atom(con.args[0])] + [_mag(a) if kind == "constant" else _atom(a) for a in con.args[1:]]
            except ValueError as exc:
                raise self.fail(where, str(exc)) from exc
            rules.append(Rule(name=rid, when=when, constraints=[
                Constraint(kind=kind, args=tuple(args), corr=tuple(corr.get(rid, ())))]))
        return rules, forbidden

    def scenario(self, known: set[str]) -> Scenario:
        """The goals file's initial state and goal over the ``known`` quantities."""
        def values(kind: str) -> dict[str, str]:
            out = {}
            for term, where in self.facts[kind]:
                try:
                    name = _atom(term.args[0])
                    out[name] = f"{_mag(term.args[1])}/{_atom(term.args[2])}"
                except ValueError as exc:
                    raise self.fail(where, str(exc)) from exc
                if name not in known:
                    raise self.fail(where, f"{kind} names an unknown quantity {name!r} (the db declares "
                                           f"{', '.join(sorted(known))})")
            return out

        return Scenario(name="goal", doc="initial state and goal from the goals file", initial=values("init"),
                        goal=values("goal"), options=Options(semantics="kuipers", quantitative=False))


def _resolution(known: list[float]) -> float:
    """The coarsest power of ten that leaves an integer witness inside every interval of known values."""
    known = sorted(known)
    gaps = [Fraction(b) - Fraction(a) for a, b in itertools.pairwise(known) if b > a]
    exponent = 0
    while gaps and any(g / Fraction(10) ** exponent < 2 for g in gaps) and exponent > -9:
        exponent -= 1
    return float(Fraction(10) ** exponent) if exponent < 0 else 1


def import_aspqsim(db: str | Path, goals: str | Path) -> Model:
    """The cpqplan model of an ASPQSIM db/goals pair (raises ModelError naming the line on bad input)."""
    imp = _Importer(Path(db), Path(goals))
    rules, forbidden = imp.rules()
    quantities = imp.quantities()
    if not quantities:
        raise ModelError("declares no quantities (no qvar facts): is it an ASPQSIM db file?", source=str(db),
                         field="qvar")
    scenario = imp.scenario(set(quantities))
    if not scenario.goal:
        raise ModelError("states no goal (no goal facts): is it an ASPQSIM goals file?", source=str(goals),
                         field="goal")
    return Model(name=imp.name, doc=f"imported from ASPQSIM facts {Path(db).name} and {Path(goals).name}",
                 quantities=quantities, rules=rules, forbidden=forbidden,
                 scenarios={"goal": scenario}, default_scenario="goal")


__all__ = ["import_aspqsim"]
