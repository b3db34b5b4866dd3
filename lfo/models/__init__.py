"""models layer: the progress function, the action classifier, training, persistence, updates.

See ``../shared/docs/architecture.md`` and ``docs/models.md``. The classes are imported
lazily so that ``import lfo.models`` does not load torch.
"""

from __future__ import annotations

__all__ = ["ActionClassifier", "ProgressModel"]  # and lfo.models.update.update(...)


def __getattr__(name: str):
    if name == "ProgressModel":
        from lfo.models.progress import ProgressModel

        return ProgressModel
    if name == "ActionClassifier":
        from lfo.models.classifier import ActionClassifier

        return ActionClassifier
    raise AttributeError(f"module 'lfo.models' has no attribute {name!r}; public names: {', '.join(__all__)}")
