"""Turn results into what JSON holds: numpy values become Python ones, NaN and infinities None."""

from __future__ import annotations

import math

import numpy as np


def jsonable(obj):
    """``obj`` with arrays as lists, numpy scalars as Python numbers, non-finite floats as None,
    dict keys as strings, tuples as lists and anything else JSON has no type for as its repr."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if obj is None or isinstance(obj, (str, int, bool)):
        return obj
    return repr(obj)
