"""Learning from the grade itself: a pairwise (Bradley-Terry) objective on final progress.

People graded whole demonstrations 0-10; what the progress function must get right is their
*order*: a demonstration graded 8 must end with more progress than one graded 4. For every
pair of graded demonstrations of the same action the model's chance that ``i`` beats ``j`` is
``sigmoid(KAPPA * (p_i - p_j))`` on final progress, trained by cross-entropy against a *soft*
target that carries the raters' disagreement (the noise model):

    P(i beats j) = Phi((mean_i - mean_j) / sqrt(v_i + v_j)),  v = (s^2 + FLOOR^2) / n_raters

where ``s^2`` is the variance of the demonstration's grades. Two demonstrations whose raters
disagree, or whose means are close, give a target near 0.5 and so little push; a pair every
rater ordered the same way far apart gives a target near 1.

It is kept together with the ordinary objective (:func:`lfo.models.progress.progress_loss` on
replayed training sequences: the within-take ramp and the negatives), so a few dozen grades
do not make the model forget what the captures taught it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy import stats

from lfo.models.datasets import Sequence, demo_poses
from lfo.models.training import make_batch

#: Slope of the model's pairwise probability in progress units (0.1 of progress = 73 %).
KAPPA = 10.0
#: Grade noise floor (grade units): even two agreeing raters are not certain.
FLOOR = 1.0


@dataclass(frozen=True)
class Graded:
    """A demonstration and its raters' grades."""

    demo: object  # Demonstration
    grades: tuple[float, ...]

    @property
    def mean(self) -> float:
        return float(np.mean(self.grades))

    @property
    def variance(self) -> float:
        """Variance of the mean grade: (rater variance + FLOOR^2) / raters."""
        g = np.asarray(self.grades, float)
        s2 = float(g.var(ddof=1)) if len(g) > 1 else 0.0
        return (s2 + FLOOR**2) / len(g)


def pair_targets(graded: list[Graded]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(i, j, P(i beats j)) for every pair i < j (the soft targets of the module docstring)."""
    n = len(graded)
    i, j = np.triu_indices(n, k=1)
    mean = np.array([g.mean for g in graded])
    var = np.array([g.variance for g in graded])
    target = stats.norm.cdf((mean[i] - mean[j]) / np.sqrt(var[i] + var[j]))
    return i, j, target.astype(np.float32)


class PairwiseLoss:
    """The Bradley-Terry cross-entropy over one action's graded demonstrations (featurised once)."""

    def __init__(self, graded: list[Graded], encoder, speed: float):
        seqs = []
        for k, g in enumerate(graded):
            poses = demo_poses(g.demo, speed, f"graded[{k}]")
            s = Sequence(poses, g.demo.moving, np.zeros(len(poses), np.float32), "graded", k)
            s.features = encoder.encode(poses, g.demo.moving)
            seqs.append(s)
        self.batch = make_batch(seqs)
        i, j, t = pair_targets(graded)
        self.i, self.j, self.target = torch.from_numpy(i), torch.from_numpy(j), torch.from_numpy(t)

    def final_logit(self, net) -> torch.Tensor:
        logit, _ = net(self.batch.x)
        last = self.batch.length - 1
        return logit[torch.arange(len(last)), last]

    def final_progress(self, net) -> torch.Tensor:
        return torch.sigmoid(self.final_logit(net))

    def __call__(self, net) -> torch.Tensor:
        if len(self.i) == 0:
            return torch.zeros(())
        p = self.final_progress(net)  # on progress, not logits: measured better (docs/models.md)
        z = KAPPA * (p[self.i] - p[self.j])
        return torch.nn.functional.binary_cross_entropy_with_logits(z, self.target)

    def pointwise(self, net, level: torch.Tensor) -> torch.Tensor:
        """BCE of final progress against each demonstration's mean grade on [0, 1] (``level``)."""
        p = self.final_progress(net).clamp(1e-5, 1 - 1e-5)
        return torch.nn.functional.binary_cross_entropy(p, level)
