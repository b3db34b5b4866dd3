"""Features of a block pair per frame: quantitative + QSRLib-style qualitative relations.

Pure numpy, vectorised over (N, T). See ``docs/features.md`` for the column layout.
"""

from lfo.features.encode import FEATURE_SETS, extract, extract_demos, extract_distinct, feature_names, qualitative_names
from lfo.features.qsr import QSRParams

__all__ = ["FEATURE_SETS", "QSRParams", "extract", "extract_demos", "extract_distinct", "feature_names", "qualitative_names"]
