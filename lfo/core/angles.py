"""Angles on the table: signed turns between bearings, and a square's yaw (defined mod pi/2)."""

from __future__ import annotations

import math

import numpy as np

HALF_PI = math.pi / 2


def wrap_pi(a):
    """Wrap an angle (or array of angles) into [-pi, pi): the signed turn between two bearings."""
    return (np.asarray(a, dtype=float) + math.pi) % (2 * math.pi) - math.pi


def wrap_quarter(theta):
    """Wrap a yaw (or array of yaws) into [-pi/4, pi/4): a square's yaw is only defined mod pi/2."""
    return (np.asarray(theta, dtype=float) + math.pi / 4) % HALF_PI - math.pi / 4
