"""Feature encoding shared by the progress model and the classifier: lfo.features + normalisation.

The encoder is plain data (feature set, QSR parameters, block size, per-column mean and scale,
column names), saved in a model's JSON so that a loaded model computes exactly the inputs it
was trained on, and refuses to run when this ``lfo.features`` has a different layout.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from lfo.core.constants import BLOCK_SIZE
from lfo.utils.errors import InputError

#: Normalised inputs are clipped to this many standard deviations (outliers, unseen layouts).
CLIP = 6.0


def _qsr_params(params: dict | None):
    """QSRParams from a plain dict (None = the defaults)."""
    if params is None:
        return None
    from lfo.features import QSRParams

    return QSRParams(**params)


def _params_dict(params) -> dict | None:
    if params is None or isinstance(params, dict):
        return params
    return dataclasses.asdict(params)


@dataclass
class FeatureEncoder:
    """Poses -> normalised feature rows (float32) for one feature set."""

    feature_set: str = "both"
    params: dict | None = None
    block_size: float = BLOCK_SIZE
    names: list[str] | None = None
    mean: np.ndarray | None = None
    scale: np.ndarray | None = None

    def __post_init__(self):
        self.params = _params_dict(self.params)
        if self.names is None:
            self.names = current_names(self.feature_set, self.params)
        self._qp = _qsr_params(self.params)

    @property
    def dim(self) -> int:
        return len(self.names)

    def raw(self, poses: np.ndarray, moving: int, prev: np.ndarray | None = None,
            start: np.ndarray | None = None) -> np.ndarray:
        """Unnormalised features (..., T, D) from lfo.features (``start``: the take's first frame,
        for a continuation of a set measured from it)."""
        from lfo import features

        return features.extract(poses, moving, block_size=self.block_size, feature_set=self.feature_set,
                                params=self._qp, prev=prev, start=start)

    def encode(self, poses: np.ndarray, moving: int, prev: np.ndarray | None = None,
               start: np.ndarray | None = None) -> np.ndarray:
        """Normalised features (..., T, D) float32, clipped to +-CLIP; non-finite values become 0."""
        return self.normalise(self.raw(poses, moving, prev, start))

    def encode_distinct(self, poses: np.ndarray, moving: int, prev: np.ndarray | None = None,
                        start: np.ndarray | None = None):
        """(distinct normalised rows (U, D), every frame's row (..., T)) with ``rows[index] == encode(...)``,
        for the qualitative set (one-hot rows repeat); None for sets with continuous columns."""
        from lfo import features

        if self.feature_set not in features.encode.DISTINCT_SETS:
            return None

        rows, index = features.extract_distinct(poses, moving, block_size=self.block_size, params=self._qp, prev=prev,
                                                feature_set=self.feature_set, start=start)
        return self.normalise(rows), index

    def normalise(self, raw: np.ndarray) -> np.ndarray:
        """:meth:`encode` of features already extracted by :meth:`raw` (may reuse ``raw``'s memory)."""
        x = np.asarray(raw, dtype=np.float32)
        if not x.flags.writeable:
            x = x.copy()
        if not np.isfinite(x).all():  # the check is ~7x cheaper than the rewrite on the hot path
            np.nan_to_num(x, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
        if self.mean is not None:  # in place: this runs on the agents' hot path
            x -= self.mean
            x /= self.scale
            np.clip(x, -CLIP, CLIP, out=x)
        return x

    def fit(self, rows: list[np.ndarray]) -> "FeatureEncoder":
        """Set mean/scale from raw feature arrays (T_i, D).

        Continuous columns are standardised; columns that only hold -1/0/1 (one-hot QSRs, flags,
        ranks) and near-constant ones are left as they are (mean 0, scale 1): standardising a
        rare one-hot symbol would turn it into a huge input.
        """
        x = np.concatenate([np.nan_to_num(r, nan=0.0, posinf=0.0, neginf=0.0) for r in rows]).astype(np.float64)
        discrete = np.all(np.isin(x, (-1.0, 0.0, 1.0)), axis=0)
        std = x.std(0)
        keep = discrete | (std <= 1e-6)
        self.mean = np.where(keep, 0.0, x.mean(0)).astype(np.float32)
        self.scale = np.where(keep, 1.0, std).astype(np.float32)
        return self

    def to_json(self) -> dict:
        return {
            "feature_set": self.feature_set, "params": self.params, "block_size": float(self.block_size),
            "names": list(self.names),
            "mean": None if self.mean is None else [float(v) for v in self.mean],
            "scale": None if self.scale is None else [float(v) for v in self.scale],
        }

    @classmethod
    def from_json(cls, d: dict, where: str = "model") -> "FeatureEncoder":
        """Rebuild from JSON and check the layout against this lfo.features (InputError if not)."""
        names = list(d["names"])
        check_layout(names, d["feature_set"], d.get("params"), where)
        mean = None if d.get("mean") is None else np.asarray(d["mean"], np.float32)
        scale = None if d.get("scale") is None else np.asarray(d["scale"], np.float32)
        if mean is not None and (len(mean) != len(names) or len(scale) != len(names)):
            raise InputError(f"{where}: normalisation has {len(mean)} columns, feature layout {len(names)}")
        return cls(d["feature_set"], d.get("params"), float(d["block_size"]), names, mean, scale)


def current_names(feature_set: str, params: dict | None = None) -> list[str]:
    """Column names this installation of lfo.features gives for ``feature_set``."""
    from lfo import features

    return list(features.feature_names(feature_set, _qsr_params(params)))


def check_layout(names: list[str], feature_set: str, params: dict | None, where: str) -> None:
    """Raise InputError saying how a saved feature layout differs from lfo.features now."""
    try:
        now = current_names(feature_set, params)
    except (KeyError, ValueError, TypeError) as exc:
        raise InputError(f"{where}: feature set {feature_set!r} with params {params} is not available here: {exc}") from None
    if now == names:
        return
    if len(now) != len(names):
        missing = [n for n in names if n not in now][:3]
        added = [n for n in now if n not in names][:3]
        raise InputError(
            f"{where}: feature layout mismatch for feature set {feature_set!r}: the model expects {len(names)} "
            f"columns, lfo.features gives {len(now)} (model-only: {missing}, new: {added}); retrain the model"
        )
    i = next(k for k, (a, b) in enumerate(zip(names, now)) if a != b)
    raise InputError(
        f"{where}: feature layout mismatch for feature set {feature_set!r}: column {i} is {names[i]!r} in the model "
        f"but {now[i]!r} in lfo.features; retrain the model"
    )
