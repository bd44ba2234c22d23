"""What the closed-loop executor talks to: a *plant*, any controllable system (docs/execution.md, "Plants").

The generic executor (`cpqplan.execute.loop`), its abstraction onto qualitative states and the rollout record
see a plant only through this protocol, so the same loop runs a plant declared in a model file's ``plant:``
section (`cpqplan.plant.mujoco_plant`) or a user's own class.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Plant(Protocol):
    """A controllable system. Quantities are numbers in the qualitative model's units (``units``)."""

    tick: float  # s, the control period: one `step` advances the plant this long
    units: Mapping[str, str]  # quantity -> unit of every quantity `read` gives
    controls: tuple[str, ...]  # the control quantities `command` takes
    episode: int | None  # ticks an episode lasts (a run goes on past the goal until then), or None
    periods: Mapping[str, float]  # quantity -> period (its unit) of the angles `read` wraps; empty if none
    frame_period: float  # s between the frames of a recording

    @property
    def time(self) -> float:
        """Simulated time since `reset` (s)."""

    def reset(self, seed: int | None = None) -> None:
        """Back to the initial condition; ``seed`` draws a perturbed one where the plant has any."""

    def read(self) -> dict[str, float]:
        """The quantities now."""

    def rates(self) -> dict[str, float]:
        """Time derivatives (per second, in the quantities' units) of the quantities the plant measures directly;
        the executor's abstraction differentiates the others itself."""

    def command_range(self, control: str) -> tuple[float, float]:
        """The commands a control quantity can take (its unit)."""

    def command(self, commands: Mapping[str, float]) -> None:
        """Set the commands of ``controls``, held until the next call (clipped to `command_range`): a plant a
        model file declares takes its control quantities; a hand-written one may take its actuators' own
        channels, for a controller that knows them (the Negotiator's track speeds and flipper target)."""

    def step(self) -> None:
        """Advance one ``tick``."""

    def failure(self) -> str | None:
        """The reason the run must stop now (the simulation diverged, a limit left), or None; once per tick."""

    def metrics(self) -> dict[str, Any]:
        """Figures of the run so far for the rollout's summary (an episode return, peaks)."""

    def frame(self, width: int, height: int) -> np.ndarray:
        """An RGB picture of the plant now (``MUJOCO_GL=osmesa`` headless); call `close` after the last."""

    def close(self) -> None:
        """Release what `frame` opened."""
