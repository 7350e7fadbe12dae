"""`sarpath bench`: the thesis' comparison over many seeds, stored in
SQLite, summarised with confidence intervals, drawn, and exported in
OMPL's benchmark log format."""

from sarpath.bench.campaign import RunSpec, expand, parse_grid, parse_seeds
from sarpath.bench.runner import Interrupted, SessionResult, run_campaign
from sarpath.bench.store import Store

__all__ = ["Interrupted", "RunSpec", "SessionResult", "Store", "expand", "parse_grid", "parse_seeds", "run_campaign"]
