"""What a capture run returns: per session what was done (a summary-table row), its cleaned
poses, and the demonstrations; shared by the ECAT reader (:mod:`lfo.capture.demos`) and the
15-class recordings (:mod:`lfo.capture.recordings`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lfo.capture.table_frame import TableFrame
from lfo.core.demonstration import Demonstration


@dataclass
class SessionReport:
    """What happened to one session (one row of the summary table)."""

    session: str
    demonstrations: int = 0
    frames: int = 0
    faces_dropped: int = 0  # non-finite / malformed corners (reader)
    faces_rejected: int = 0  # read but failed verification or were outliers (projection)
    frames_filled: int = 0
    flicker_rejected: int = 0
    gaps_rerouted: int = 0  # gaps refilled round the other block (lfo.capture.occlusion)
    frames_cleared: int = 0  # filled frames moved out of the other block's footprint (lfo.capture.occlusion.clear_of)
    mostly_filled: int = 0  # takes whose mover was seen in under 30 % of the span (lfo.core.frame_runs)
    frames_held: int = 0  # margin frames after a span showing the next take, held at the take's end (lfo.capture.margins)
    salience_disagreements: int = 0
    skipped: int = 0  # annotations skipped (warnings)
    notes: list[str] = field(default_factory=list)


@dataclass
class SessionCapture:
    """One session's cleaned poses and frame (for plots and the 3-D scene)."""

    session: str
    names: list[str]
    poses: np.ndarray  # (L, 2, 3)
    frame: TableFrame


@dataclass
class CaptureResult:
    """Output of :func:`load_captures`."""

    demos: list[Demonstration]
    reports: list[SessionReport]
    sessions: list[SessionCapture] = field(default_factory=list)

    @property
    def warnings(self) -> int:
        return sum(r.skipped for r in self.reports)
