"""The ``plant:`` section of a model file: how the qualitative model's quantities map onto a MuJoCo simulation.

It is a schema only (docs/modelling.md, "Plants"); `cpqplan.plant` resolves it against the loaded MJCF, where
an unknown joint, sensor, body or actuator, a unit that does not match the quantity's, or a command range the
actuator cannot give is a ModelError naming the field.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator


class _Record(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Suite(_Record):
    """A task of the DeepMind Control Suite (``dm_control.suite.load(domain, task)``): its own MJCF, physics
    stepping, initial-state distribution and reward; ``scenarios`` names the task of a scenario whose own
    initial state is another task's (the cart-pole's ``balance``)."""

    domain: str
    task: str
    scenarios: dict[str, str] = Field(default_factory=dict)  # scenario -> task, where not ``task``


class Reading(_Record):
    """Where a quantity's number comes from, in ``unit`` (converted to the quantity's own unit).

    Exactly one of ``joint`` (its position; with ``derivative`` 1 or 2 its velocity or acceleration),
    ``sensor`` (its first value), ``body`` with ``axis`` (the body's world position) or ``expression`` (of
    other readings, the control quantities' commands and the model's parameters) is given. ``sign``,
    ``offset`` (in ``unit``, added after the sign) and ``period`` (an angle wrapped into (-period/2,
    period/2]) map the simulator's convention onto the model's.
    """

    joint: str | None = None
    sensor: str | None = None
    body: str | None = None
    axis: Literal["x", "y", "z"] | None = None
    expression: str | None = None
    derivative: Literal[0, 1, 2] = 0
    unit: str = "1"
    sign: Literal[-1, 1] = 1
    offset: float = 0.0
    period: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _one_source(self) -> Reading:
        given = [k for k in ("joint", "sensor", "body", "expression") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of joint, sensor, body or expression (given: {given or 'none'})")
        if (self.body is None) != (self.axis is None):
            raise ValueError("a body reading needs an axis (x, y or z), and only a body reading has one")
        if self.derivative and self.joint is None:
            raise ValueError("a derivative of a joint's position needs the joint")
        return self


class Actuator(_Record):
    """The actuator a control quantity drives: the command is the actuator's output (force or torque, in
    ``unit``), sent as the control signal that gives it; ``limit`` (an expression over the model's parameters,
    e.g. the force limit a scenario sets) caps the command below the actuator's own range."""

    actuator: str
    unit: str = "N"
    limit: str | float | None = None


class Plant(_Record):
    """A model's simulated plant: the MJCF (a file beside the model, or a suite task), the readings of its
    quantities and the actuators of its control quantities."""

    mjcf: str | None = None
    suite: Suite | None = None
    tick: float | None = Field(default=None, gt=0)  # s, the control period (default: the suite's, or 10 ms)
    initial: dict[str, float] = Field(default_factory=dict)  # joint -> position (its MuJoCo unit), MJCF plants
    quantities: dict[str, Reading] = Field(default_factory=dict)
    controls: dict[str, Actuator] = Field(default_factory=dict)
    episode: int | None = Field(default=None, gt=0)  # control ticks an episode lasts (runs go on past the goal)
    success_return: float | None = None  # an episode succeeds when its return reaches this (suite plants)

    @model_validator(mode="after")
    def _one_mjcf(self) -> Plant:
        if (self.mjcf is None) == (self.suite is None):
            raise ValueError("give the plant's MJCF as exactly one of mjcf (a file) or suite (domain and task)")
        if self.initial and self.suite is not None:
            raise ValueError("a suite task sets its own initial state: initial is for mjcf plants")
        if self.success_return is not None and self.suite is None:
            raise ValueError("success_return needs a reward: only suite plants have one")
        return self
