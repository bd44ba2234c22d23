"""Plants: the controllable systems plans are executed on (docs/execution.md, "Plants").

`Plant` is the protocol the generic executor works through; `build_plant` makes one from a model file's
``plant:`` section (an MJCF file, or a DeepMind Control Suite task).
"""

from .mujoco_plant import MujocoPlant, build_plant
from .protocol import Plant

__all__ = ["MujocoPlant", "Plant", "build_plant"]
