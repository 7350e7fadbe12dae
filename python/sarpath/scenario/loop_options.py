"""The loop's options (`loop:` in a scene file): how the receding-horizon
loop behaves around the thesis' plan -> fly to `P(2)` -> sense -> replan,
and the profiles that set them all at once (docs/loop.md)."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, model_validator

from sarpath.scenario.declared import CONFIG as _CONFIG
from sarpath.scenario.fields import err as _err
from sarpath.scenario.fields import fmt as _fmt


class LoopOptions(BaseModel):
    """How the receding-horizon loop behaves around the thesis' plan -> fly
    to `P(2)` -> sense -> replan (docs/loop.md). ``profile`` sets every
    option at once: ``default`` (sarpath's loop) or ``thesis`` (fly to
    `P(2)`, no turn after a failed plan, iterations counted as the thesis
    counts them, no recovery); options given beside it override it."""

    model_config = _CONFIG
    profile: Literal["default", "thesis"] = "default"
    #: while flying to P(2), stop where the map built in flight shows the
    #: rest of the segment blocked, and replan there
    stop_short: bool = True
    #: after a failed plan, turn 90 degrees (a fixed laser sees behind it)
    turn_on_failure: bool = True
    #: `iterations` counts failed planning iterations too (the thesis counts
    #: the iterations that flew)
    count_failed_iterations: bool = True
    #: before flying to P(2), check the segment on the planner's own map and
    #: fly only its free part (a planner that checks less, e.g. GPRM's edge
    #: outside its grid, never flies into what the map shows)
    guard_segment: bool = True
    #: when the map closes in on the vehicle (its own voxel blocked),
    #: retrace the flown path, or move to the nearest free voxel, and replan;
    #: when it closes the goal's voxel, aim at the nearest free voxel within
    #: the goal tolerance
    recover: bool = True
    #: on a map that blocks unknown space, when no plan reaches the goal,
    #: plan to the reachable frontier nearest the goal and look from there
    subgoal: bool = True
    #: on a map that blocks unknown space, after a failed plan, hover for a
    #: second scanning while turning at 45 deg/s, before planning again
    look_around: bool = True
    #: with ``subgoal``, how far a frontier still is from the goal:
    #: ``straight``, the straight line (through walls the map has seen), or
    #: ``round``, the way round what the map has seen occupied, through
    #: unknown space as though it were free (docs/loop.md)
    frontier: Literal["straight", "round"] = "straight"
    #: how the vehicle moves to P(2) (sarpath.motion): ``linear``, the
    #: thesis' ideal (cruise speed from the first instant, stopping dead),
    #: ``stop``, rest to rest under the vehicle's limits (Ruckig), braking
    #: under them where it stops short, or ``smooth``, state to state,
    #: arriving at P(2) moving towards P(3) (Ruckig, checked on the map,
    #: else ``stop``); both never faster than the vehicle can stop inside
    #: what it has seen free
    motion: Literal["linear", "stop", "smooth"] = "linear"
    #: under ``smooth`` motion, plan again on the move: at the first scan
    #: this long (s) into a move that has scans left, from the vehicle's
    #: state there, so that it need not slow to P(2) for a plan the map
    #: has outgrown; None plans at P(2), as the thesis
    replan_every_s: float | None = None

    @model_validator(mode="after")
    def _replan_on_the_move(self) -> LoopOptions:
        r = self.replan_every_s
        if r is not None and not (math.isfinite(r) and r > 0):
            raise _err(f"loop.replan_every_s must be a positive number of seconds, got {_fmt(r)}")
        if r is not None and self.motion != "smooth":
            raise _err(f"loop.replan_every_s plans on the move, so it needs loop.motion smooth, got {self.motion!r}")
        return self

    @model_validator(mode="before")
    @classmethod
    def _apply_profile(cls, v: Any) -> Any:
        if isinstance(v, str):
            v = {"profile": v}
        if not isinstance(v, dict):
            return v
        profile = v.get("profile", "default")
        if profile not in LOOP_PROFILES:
            raise _err(f"loop.profile must be one of {', '.join(LOOP_PROFILES)}, got {_fmt(profile)}")
        return {**LOOP_PROFILES[profile], **v}


#: the options each profile sets
LOOP_PROFILES: dict[str, dict[str, Any]] = {
    "default": {"stop_short": True, "turn_on_failure": True, "count_failed_iterations": True,
                "guard_segment": True, "recover": True, "subgoal": True, "look_around": True, "frontier": "straight",
                "motion": "linear", "replan_every_s": None},
    "thesis": {"stop_short": False, "turn_on_failure": False, "count_failed_iterations": False,
               "guard_segment": True, "recover": False, "subgoal": False, "look_around": False, "frontier": "straight",
               "motion": "linear", "replan_every_s": None},
}
