"""lfo: learn to perform spatial actions from a few human demonstrations.

Data flow (one package per stage): capture -> features -> models -> agents/sim -> evaluate/review.
"""

__version__ = "0.1.0"
