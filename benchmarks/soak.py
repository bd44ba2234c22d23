"""The long differential soak: random models through both engines and the validator, for a while.

    python benchmarks/soak.py [--models N | --budget SECONDS] [--seed S] [--workers W] [--cap SECONDS]
                              [--stall SECONDS] [--out DIR]

Draws models with the random-model strategies of tests/test_differential.py and judges each with its oracle
(``compare``: the explicit engine, CP-SAT and the validator must agree): every model qualitatively under
bratko and kuipers, and a model with numeric landmark values also quantitatively under both. The test file
runs the same comparisons with a small budget in CI; this is the long run.

CP-SAT runs with one worker and ``--cap`` seconds per solve. A comparison is a *stall* when a CP-SAT solve
times out or takes longer than ``--stall`` seconds, a *disagreement* when the oracle fails, a *crash* on any
other exception; each is saved to ``--out`` as the model's YAML (its scenario carries the semantics, the
numeric layer and the horizon) beside a .txt saying what happened. ``--workers`` processes run the seeds
S, S+1, ...; each prints its progress. Exits 1 if anything was found. (The oracle's own independent witness
search, in the test file, has no time limit.)
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.engines.explicit.planner import PlanResult
from cpqplan.status import Status

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_differential as oracle  # the strategies and the comparison live with the tests

BATCH = 50  # models per Hypothesis run: the budget is checked between runs, and each run has its own seed
SEMANTICS = ("bratko", "kuipers")
PLURAL = {"disagreement": "disagreements", "stall": "stalls", "crash": "crashes"}


@dataclass
class Tally:
    """What one soak process saw."""

    seed: int
    models: int = 0
    comparisons: int = 0
    slowest: float = 0.0
    found: dict[str, int] = field(default_factory=lambda: {"disagreement": 0, "stall": 0, "crash": 0})

    def line(self, began: float) -> str:
        rate = self.comparisons / max(time.monotonic() - began, 1e-9)
        found = ", ".join(f"{n} {PLURAL[kind]}" for kind, n in self.found.items())
        return (f"[seed {self.seed}] {self.models} models, {self.comparisons} comparisons ({rate:.1f}/s), {found}; "
                f"slowest CP-SAT solve {self.slowest:.2f} s")


class Soak:
    """One process's soak: a timed CP-SAT in the oracle, the comparisons, and what they find."""

    def __init__(self, tally: Tally, cap: float, stall: float, out: Path, every: float) -> None:
        self.tally, self.stall, self.out, self.every = tally, stall, out, every
        self.options = cpsat.SolverOptions(workers=1, timeout=cap)
        self.slow: list[str] = []  # this comparison's CP-SAT stalls
        self.began = self.shown = time.monotonic()
        oracle.constraint_programming = self.timed_cpsat

    def timed_cpsat(self, problem: cpqplan.Problem, horizon: int) -> PlanResult | cpqplan.ProblemError:
        """The oracle's CP-SAT call, with the time limit, timed."""
        start = time.monotonic()
        try:
            result = cpsat.plan(problem, horizon, options=self.options)
        except cpqplan.ProblemError as exc:
            result = exc
        seconds = time.monotonic() - start
        self.tally.slowest = max(self.tally.slowest, seconds)
        if seconds > self.stall or getattr(result, "status", None) == Status.TIMEOUT:
            self.slow.append(f"CP-SAT took {seconds:.2f} s at horizon {horizon}: {getattr(result, 'status', result)}")
        return result

    def compare(self, spec: cpqplan.Model, semantics: str, quantitative: bool) -> None:
        spec = oracle.with_options(spec, semantics=semantics, quantitative=quantitative)
        self.slow = []
        kind, text = None, ""
        try:
            oracle.compare(*oracle.build(spec))
        except AssertionError as exc:
            kind, text = "disagreement", str(exc)
        except Exception:  # a crash is a finding, with its traceback
            kind, text = "crash", traceback.format_exc()
        if self.slow:  # a time-out also fails the oracle's status check: it is a stall, not a disagreement
            kind, text = "stall", "\n".join(self.slow) + (f"\n\n{text}" if text else "")
        self.tally.comparisons += 1
        if kind:
            self.save(kind, spec, text)

    def save(self, kind: str, spec: cpqplan.Model, text: str) -> None:
        self.tally.found[kind] += 1
        stem = self.out / f"{kind}-{self.tally.seed}-{sum(self.tally.found.values())}"
        self.out.mkdir(parents=True, exist_ok=True)
        stem.with_suffix(".yaml").write_text(cpqplan.dump_yaml(spec))
        stem.with_suffix(".txt").write_text(text + "\n")
        print(f"[seed {self.tally.seed}] {kind}: {stem.with_suffix('.yaml')}", flush=True)

    def model(self, numeric: bool, spec: cpqplan.Model) -> None:
        for semantics in SEMANTICS:
            self.compare(spec, semantics, quantitative=False)
            if numeric:
                self.compare(spec, semantics, quantitative=True)
        self.tally.models += 1
        if time.monotonic() - self.shown >= self.every:
            self.shown = time.monotonic()
            print(self.tally.line(self.began), flush=True)


def run_batch(soak: Soak, batch_seed: int, wanted: int, end: float | None) -> None:
    """One Hypothesis run of up to BATCH models (generation only: nothing is shrunk or replayed)."""
    @seed(batch_seed)
    @settings(max_examples=BATCH, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(drawn=st.booleans().flatmap(lambda numeric: oracle.cases(numeric).map(lambda spec: (numeric, spec))))
    def batch(drawn: tuple[bool, cpqplan.Model]) -> None:
        if soak.tally.models < wanted and (end is None or time.monotonic() < end):
            soak.model(*drawn)

    batch()


def soak_process(first_seed: int, models: float, budget: float | None, cap: float, stall: float, out: Path,
                 every: float) -> Tally:
    """Soak until ``models`` models or ``budget`` seconds; the batches' seeds follow from ``first_seed``."""
    soak = Soak(Tally(first_seed), cap, stall, out, every)
    end = None if budget is None else time.monotonic() + budget
    batch_seed = first_seed * 1_000_003
    while soak.tally.models < models and (end is None or time.monotonic() < end):
        before = soak.tally.models
        run_batch(soak, batch_seed, models, end)
        batch_seed += 1
        if soak.tally.models == before:  # Hypothesis ran out of distinct models
            break
    print(soak.tally.line(soak.began) + " (done)", flush=True)
    return soak.tally


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    limit = parser.add_mutually_exclusive_group()
    limit.add_argument("--models", type=int, help="models in all (default: no limit, with --budget)")
    limit.add_argument("--budget", type=float, help="seconds (default 600 without --models)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1, help="soak processes (seeds S, S+1, ...)")
    parser.add_argument("--cap", type=float, default=60.0, help="CP-SAT time limit per solve, seconds")
    parser.add_argument("--stall", type=float, default=5.0, help="a CP-SAT solve slower than this is a stall")
    parser.add_argument("--every", type=float, default=30.0, help="seconds between progress lines")
    parser.add_argument("--out", type=Path, default=Path("soak-findings"))
    args = parser.parse_args()
    budget = 600.0 if args.models is None and args.budget is None else args.budget
    shares = [float("inf") if args.models is None else args.models // args.workers + (i < args.models % args.workers)
              for i in range(args.workers)]
    jobs = [(args.seed + i, share, budget, args.cap, args.stall, args.out, args.every)
            for i, share in enumerate(shares)]
    if args.workers == 1:
        tallies = [soak_process(*jobs[0])]
    else:
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            tallies = pool.starmap(soak_process, jobs)
    found = {kind: sum(t.found[kind] for t in tallies) for kind in tallies[0].found}
    print(f"soak: {sum(t.models for t in tallies)} models, {sum(t.comparisons for t in tallies)} comparisons, "
          + ", ".join(f"{n} {PLURAL[kind]}" for kind, n in found.items())
          + (f"; saved to {args.out}" if any(found.values()) else ""))
    sys.exit(1 if any(found.values()) else 0)


if __name__ == "__main__":
    main()
