"""Quantitative per-frame features of a block pair, vectorised over any (..., T) batch.

Roles are fixed for the whole demonstration: M = the moving block (the sentence's subject,
``moving``), S = the static block. The original system re-chose roles every few frames and
corrupted its relative features; it also dropped absolute distance and direction, which blurred
"next to" with "closer" -- both stay in here.

Yaws are only meaningful mod pi/2 (a square seen from above), so they enter as sin/cos of
4*theta. S's own frame is its yaw wrapped into [-pi/4, pi/4) (the face normal nearest table +x).
Differences are per frame (at the capture's 30 fps; agent steps are interpolated to frames
first), from the previous frame, and 0 on a first frame that has none (``has_prev`` = 0).

Columns (name, unit, range):

====================  ==========  ===============  ===========================================
name                  unit        range            meaning
====================  ==========  ===============  ===========================================
m.x, m.y              m           table, ~±0.76    M's centre, table frame
m.sin4yaw, m.cos4yaw  1           [-1, 1]          M's yaw (mod pi/2) as sin/cos of 4*theta
s.x, s.y              m           table, ~±0.76    S's centre
s.sin4yaw, s.cos4yaw  1           [-1, 1]          S's yaw
rel.dx, rel.dy        m           ~±1.5            M - S, table axes
rel.dist              m           [0, ~2.2]        centre distance (absolute)
rel.sin_bearing,      1           [-1, 1]          direction S -> M in the table frame
rel.cos_bearing                                    (absolute direction; 0 when coincident)
rel.u, rel.v          m           ~±1.5            M's centre in S's frame
rel.sin_bearing_s,    1           [-1, 1]          direction S -> M in S's frame
rel.cos_bearing_s
rel.sin4yaw,          1           [-1, 1]          relative yaw theta_M - theta_S mod pi/2,
rel.cos4yaw                                        as sin/cos of 4*(theta_M - theta_S)
d.m.x, d.m.y          m/frame     ~±0.05           M's displacement since the previous frame
d.m.yaw               rad/frame   [-pi/4, pi/4)    M's yaw change (shortest, mod pi/2)
d.m.speed             m/frame     [0, ~0.07]       |d.m.xy|
d.s.x, d.s.y,         as for M                     the same for S
d.s.yaw, d.s.speed
d.rel.dist            m/frame     ~±0.1            change of rel.dist (< 0 = closing in)
d.rel.bearing         rad/frame   [-pi, pi)        change of the table-frame bearing
                                                   (> 0 = M circles S counter-clockwise)
d.rel.yaw             rad/frame   [-pi/4, pi/4)    change of the relative yaw (mod pi/2)
sal.m, sal.s          1           [0, 1)           salience = share of the pair's motion:
                                                   speed / (speed_M + speed_S + mos)
sal.rank              1           {-1, 0, 1}       +1 M moves more than S by > mos, -1 S
                                                   does, 0 neither (salience ranking)
has_prev              1           {0, 1}           0 on a first frame with no previous frame
====================  ==========  ===============  ===========================================
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo.core.angles import wrap_pi, wrap_quarter


@dataclass(frozen=True)
class Column:
    """One documented feature column."""

    name: str
    unit: str
    range: str
    doc: str


def _cols(spec: list[tuple[str, str, str, str]]) -> tuple[Column, ...]:
    return tuple(Column(*s) for s in spec)


#: The quantitative columns in order (see the module docstring for the table).
COLUMNS: tuple[Column, ...] = _cols([
    ("m.x", "m", "table extent", "moving block centre x, table frame"),
    ("m.y", "m", "table extent", "moving block centre y, table frame"),
    ("m.sin4yaw", "1", "[-1, 1]", "sin(4 theta_M): yaw mod pi/2"),
    ("m.cos4yaw", "1", "[-1, 1]", "cos(4 theta_M)"),
    ("s.x", "m", "table extent", "static block centre x"),
    ("s.y", "m", "table extent", "static block centre y"),
    ("s.sin4yaw", "1", "[-1, 1]", "sin(4 theta_S)"),
    ("s.cos4yaw", "1", "[-1, 1]", "cos(4 theta_S)"),
    ("rel.dx", "m", "~[-1.5, 1.5]", "x_M - x_S, table axes"),
    ("rel.dy", "m", "~[-1.5, 1.5]", "y_M - y_S, table axes"),
    ("rel.dist", "m", "[0, ~2.2]", "centre distance"),
    ("rel.sin_bearing", "1", "[-1, 1]", "sin of the direction S->M in the table frame (0 if coincident)"),
    ("rel.cos_bearing", "1", "[-1, 1]", "cos of the direction S->M in the table frame (0 if coincident)"),
    ("rel.u", "m", "~[-1.5, 1.5]", "M's centre along S's x axis (S yaw wrapped to [-pi/4, pi/4))"),
    ("rel.v", "m", "~[-1.5, 1.5]", "M's centre along S's y axis"),
    ("rel.sin_bearing_s", "1", "[-1, 1]", "sin of the direction S->M in S's frame"),
    ("rel.cos_bearing_s", "1", "[-1, 1]", "cos of the direction S->M in S's frame"),
    ("rel.sin4yaw", "1", "[-1, 1]", "sin(4 (theta_M - theta_S)): relative yaw mod pi/2"),
    ("rel.cos4yaw", "1", "[-1, 1]", "cos(4 (theta_M - theta_S))"),
    ("d.m.x", "m/frame", "~[-0.05, 0.05]", "moving block x displacement since the previous frame"),
    ("d.m.y", "m/frame", "~[-0.05, 0.05]", "moving block y displacement"),
    ("d.m.yaw", "rad/frame", "[-pi/4, pi/4)", "moving block yaw change, shortest mod pi/2"),
    ("d.m.speed", "m/frame", "[0, ~0.07]", "moving block speed"),
    ("d.s.x", "m/frame", "~[-0.05, 0.05]", "static block x displacement"),
    ("d.s.y", "m/frame", "~[-0.05, 0.05]", "static block y displacement"),
    ("d.s.yaw", "rad/frame", "[-pi/4, pi/4)", "static block yaw change"),
    ("d.s.speed", "m/frame", "[0, ~0.07]", "static block speed"),
    ("d.rel.dist", "m/frame", "~[-0.1, 0.1]", "change of rel.dist (< 0: closing in)"),
    ("d.rel.bearing", "rad/frame", "[-pi, pi)", "change of the table-frame bearing (> 0: M circles S CCW)"),
    ("d.rel.yaw", "rad/frame", "[-pi/4, pi/4)", "change of the relative yaw, mod pi/2"),
    ("sal.m", "1", "[0, 1)", "salience of M: speed_M / (speed_M + speed_S + mos)"),
    ("sal.s", "1", "[0, 1)", "salience of S: speed_S / (speed_M + speed_S + mos)"),
    ("sal.rank", "1", "{-1, 0, 1}", "+1: M moves more than S by > mos; -1: S does; 0: neither"),
    ("has_prev", "1", "{0, 1}", "0 on a first frame without a previous frame (differences are 0)"),
])

NAMES: tuple[str, ...] = tuple(c.name for c in COLUMNS)


def compute(cur: np.ndarray, before: np.ndarray, has_prev: np.ndarray, mos: float, out: np.ndarray) -> None:
    """Fill ``out[:len(COLUMNS)]`` with the quantitative features.

    Args:
        cur: (..., T, 2, 3) poses with the moving block first, float64.
        before: the same shape, the previous frame of every frame (frame 0: the given
            previous frame, or a copy of frame 0).
        has_prev: (..., T) 1.0 where ``before`` is a real previous frame.
        mos: salience dead band, metres per frame (QSRParams.mos).
        out: (D, ..., T) float32 array, feature axis first (contiguous column writes are
            several times faster than strided ones); rows 0..len(COLUMNS)-1 are written.
    """
    m, s = cur[..., 0, :], cur[..., 1, :]
    pm, ps = before[..., 0, :], before[..., 1, :]
    col = iter(range(len(COLUMNS)))

    def put(v):
        out[next(col)] = v

    for blk in (m, s):
        put(blk[..., 0])
        put(blk[..., 1])
        put(np.sin(4 * blk[..., 2]))
        put(np.cos(4 * blk[..., 2]))

    def relative(m, s):
        dx, dy = m[..., 0] - s[..., 0], m[..., 1] - s[..., 1]
        dist = np.hypot(dx, dy)
        bearing = np.arctan2(dy, dx)
        return dx, dy, dist, bearing

    dx, dy, dist, bearing = relative(m, s)
    _, _, pdist, pbearing = relative(pm, ps)
    put(dx)
    put(dy)
    put(dist)
    inv = np.where(dist > 0, 1.0 / np.where(dist > 0, dist, 1.0), 0.0)
    put(dy * inv)
    put(dx * inv)
    ys = wrap_quarter(s[..., 2])
    c, sn = np.cos(ys), np.sin(ys)
    u, v = c * dx + sn * dy, -sn * dx + c * dy
    put(u)
    put(v)
    put(v * inv)
    put(u * inv)
    ryaw = m[..., 2] - s[..., 2]
    put(np.sin(4 * ryaw))
    put(np.cos(4 * ryaw))

    speeds = []
    for blk, pblk in ((m, pm), (s, ps)):
        ddx, ddy = blk[..., 0] - pblk[..., 0], blk[..., 1] - pblk[..., 1]
        put(ddx)
        put(ddy)
        put(wrap_quarter(blk[..., 2] - pblk[..., 2]))
        speed = np.hypot(ddx, ddy)
        put(speed)
        speeds.append(speed)
    put(dist - pdist)
    both = (dist > 0) & (pdist > 0)
    put(np.where(both, wrap_pi(bearing - pbearing), 0.0))
    put(wrap_quarter(ryaw - (pm[..., 2] - ps[..., 2])))
    vm, vs = speeds
    total = vm + vs + mos
    total = np.where(total > 0, total, 1.0)
    put(vm / total)
    put(vs / total)
    put(np.sign(vm - vs) * (np.abs(vm - vs) > mos))
    put(has_prev)
    assert next(col, None) is None, "every documented column is written"
