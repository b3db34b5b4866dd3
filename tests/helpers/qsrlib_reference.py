"""A scalar, one-timestep-at-a-time restatement of QSRLib's relation definitions (tests only).

Written from QSRLib's published definitions (strands-project/strands_qsr_lib: cardir,
argd, mos, qtccs with the double cross built from lines and a point-side test), deliberately
in the same step-by-step geometric form rather than the vectorised projections of
``lfo.features.qsr``, so that agreement between the two is a real check.
"""

from __future__ import annotations

import math

_CARDIR_BINS = {0: "s", 1: "sw", 2: "w", 3: "nw", 4: "n", 5: "ne", 6: "e", 7: "se"}


def cardir(a, b):
    """Direction of A relative to B from the two centres (bounding-box centres in QSRLib)."""
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    if dx == 0 and dy == 0:
        return "eq"
    angle = math.degrees(math.atan2(dx, dy)) + 22.5
    if angle < 0.0:
        angle += 360.0
    # An angle that rounds to exactly 360.0 (just below the s/se boundary) makes QSRLib look up
    # bin 8 and return None; lfo.features.qsr wraps it to bin 0 (s), and so does this.
    return _CARDIR_BINS[math.floor(angle / 45.0) % 8]


def argd(d, relations_and_values):
    """Label of the smallest threshold d does not exceed; the largest label beyond."""
    ordered = sorted(relations_and_values.items(), key=lambda kv: kv[1])
    for label, threshold in ordered:
        if d <= threshold:
            return label
    return ordered[-1][0]


def mos(now, before, q):
    return "m" if math.hypot(now[0] - before[0], now[1] - before[1]) > q else "s"


def _side(point, p1, p2, q):
    """-1 / +1 for a point right / left of the directed line p1->p2 farther than q, else 0."""
    x0, y0 = point
    test = (x0 - p1[0]) * (p2[1] - p1[1]) - (p2[0] - p1[0]) * (y0 - p1[1])
    length = math.hypot(p2[0] - p1[0], p2[1] - p1[1])
    if length == 0:
        return 0
    dist = abs((p2[0] - p1[0]) * (y0 - p1[1]) - (p2[1] - p1[1]) * (x0 - p1[0])) / length
    if test > 0 and dist > q:
        return -1
    if test < 0 and dist > q:
        return 1
    return 0


def qtcc(k0, k1, l0, l1, q):
    """QTC_C (q1, q2, q4, q5) for k moving k0->k1 and l moving l0->l1 (double cross at t-1)."""
    d = (l0[0] - k0[0], l0[1] - k0[1])
    perp = (-d[1], d[0])  # the connecting line turned by +90 degrees
    # Line through k0 orthogonal to k0->l0, and the same through l0.
    k_line = ((k0[0] - perp[0] / 2, k0[1] - perp[1] / 2), (k0[0] + perp[0] / 2, k0[1] + perp[1] / 2))
    l_line = ((k_line[0][0] + d[0], k_line[0][1] + d[1]), (k_line[1][0] + d[0], k_line[1][1] + d[1]))
    # The connecting line, extended by half its length at both ends.
    ext = ((k0[0] - d[0] / 2, k0[1] - d[1] / 2), (l0[0] + d[0] / 2, l0[1] + d[1] / 2))
    q1 = _side(k1, k_line[0], k_line[1], q)
    q2 = _side(l1, l_line[1], l_line[0], q)  # reversed so that toward k is -
    q4 = -_side(k1, ext[0], ext[1], q)  # side constraints are inverted
    q5 = -_side(l1, ext[1], ext[0], q)
    return (q1, q2, q4, q5)


def qtcc_string(codes):
    return ",".join({-1: "-", 0: "0", 1: "+"}[c] for c in codes)
