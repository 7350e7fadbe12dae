"""A flight in time: the pieces the vehicle flew one after the other
(moves, braking, hovering while it scans or looks round), each with its
start and heading, sampled at a stated rate for the results."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from sarpath.motion import Hover, Peaks, Piece

_F64 = npt.NDArray[np.float64]

#: the rate of the samples a flight's result keeps (Hz)
SAMPLE_HZ = 10.0


@dataclass(frozen=True)
class _Stretch:
    start_s: float
    piece: Piece
    #: heading at its start (deg), how fast it turns (deg/s) and for how long (s)
    yaw_deg: float
    yaw_rate: float
    turn_s: float

    def yaw_at(self, t: _F64) -> _F64:
        return self.yaw_deg + self.yaw_rate * np.minimum(np.minimum(t, self.piece.duration), self.turn_s)


@dataclass
class Timeline:
    stretches: list[_Stretch] = field(default_factory=list)

    @property
    def duration(self) -> float:
        last = self.stretches[-1] if self.stretches else None
        return last.start_s + last.piece.duration if last else 0.0

    def add(self, piece: Piece, yaw_deg: float, yaw_rate: float = 0.0, turn_s: float = np.inf) -> None:
        """`piece` flown next, from the end of the last one, turning at
        `yaw_rate` from `yaw_deg` for its first `turn_s` seconds."""
        self.stretches.append(_Stretch(self.duration, piece, yaw_deg, yaw_rate, turn_s))

    def peaks(self) -> Peaks:
        return Peaks.of([s.piece.peaks() for s in self.stretches])

    def moves(self) -> list[Piece]:
        """The pieces that went somewhere (not hovering), in order."""
        return [s.piece for s in self.stretches if not isinstance(s.piece, Hover)]

    def path(self, start: npt.ArrayLike) -> tuple[_F64, float]:
        """Where the vehicle went from `start`, as a polyline (each piece's
        `path`, curves as chords), and the largest distance (m) a chord
        strays from what was flown."""
        parts = [piece.path() for piece in self.moves()]
        points = np.vstack([np.asarray(start, dtype=np.float64).reshape(1, 3), *(p[1:] for p, _ in parts)])
        return points, max([0.0, *(chord for _, chord in parts)])

    def samples(self, rate_hz: float = SAMPLE_HZ) -> dict[str, _F64]:
        """Every 1 / `rate_hz` s from 0 to the end (included): `t` (s),
        `position`, `velocity`, `acceleration` (N, 3) and `yaw_deg` (N,)."""
        total = self.duration
        t = np.append(np.arange(int(np.ceil(total * rate_hz - 1e-9))) / rate_hz, total)
        out = {"t": t, "position": np.zeros((len(t), 3)), "velocity": np.zeros((len(t), 3)),
               "acceleration": np.zeros((len(t), 3)), "yaw_deg": np.zeros(len(t))}
        starts = np.array([s.start_s for s in self.stretches])
        # each sample in the last stretch started at or before it (the end in the last one)
        owner = np.maximum(np.searchsorted(starts, t, side="right") - 1, 0)
        for i in np.unique(owner) if len(starts) else ():
            s, mine = self.stretches[i], owner == i
            local = t[mine] - s.start_s
            state = s.piece.at(local)
            out["position"][mine], out["velocity"][mine] = state.position, state.velocity
            out["acceleration"][mine] = state.acceleration
            out["yaw_deg"][mine] = s.yaw_at(local)
        return out

    def to_dict(self, rate_hz: float = SAMPLE_HZ) -> dict[str, Any]:
        """The samples and peaks as a result's JSON keeps them (None: unbounded)."""
        peaks = self.peaks()
        return {"rate_hz": rate_hz, "flight_time_s": self.duration, "peak_speed": peaks.speed,
                "peak_accel": peaks.accel, "peak_jerk": peaks.jerk,
                **{k: v.tolist() for k, v in self.samples(rate_hz).items()}}
