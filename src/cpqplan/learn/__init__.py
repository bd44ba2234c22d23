"""Trial-and-error learning of a plan's policy (the seed paper's last stage; docs/learning.md).

The generic parts: a policy's parameter box (`space.PolicySpace`), the Metropolis–Hastings sampler that
searches it (`sampler.Sampler`), its result (`result.LearnResult`), and the learner of the generic executor's
policies on a model's own plant (`plant_learning.learn_plant`). The Negotiator's learner, its policy space,
reward and robot perturbations live with its simulator (`cpqplan.robot.learning`).
"""

from .plant_learning import PlantSpace, learn_plant, plant_space
from .result import LearnResult
from .sampler import Evaluation, Sampler, Trial
from .space import Parameter, PolicySpace, state_ranges

__all__ = [
    "Evaluation",
    "LearnResult",
    "Parameter",
    "PlantSpace",
    "PolicySpace",
    "Sampler",
    "Trial",
    "learn_plant",
    "plant_space",
    "state_ranges",
]
