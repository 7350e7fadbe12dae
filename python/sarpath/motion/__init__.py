"""Timed motion: how the vehicle moves from its state to `P(2)`, and
when it scans on the way (`loop.motion`: `linear`, the thesis' ideal;
`stop`, rest to rest; `smooth`, not stopping at each `P(2)`), every move
but the ideal from the real Ruckig library, solved, sampled and checked in
the core (crates/sarpath-core/src/motion/, the `ruckig` crate)."""

from sarpath.motion.choice import TURN_ROOM, Motion
from sarpath.motion.moves import (CHORD_ERROR, Brake, Braked, Hover, LinearMove, Move, Piece, SmoothMove, State,
                                  StopMove, stopping_distance, stopping_speed)
from sarpath.motion.profile import Limits, Peaks, Samples

__all__ = ["CHORD_ERROR", "TURN_ROOM", "Brake", "Braked", "Hover", "Limits", "LinearMove", "Motion", "Move", "Peaks",
           "Piece", "Samples", "SmoothMove", "State", "StopMove", "stopping_distance", "stopping_speed"]
