"""`sarpath tune`: a planner's parameters tuned to a site with Optuna,
its flights flown and stored as `sarpath bench` flies them.

* :mod:`~sarpath.tune.space`: the search space from the declared parameters;
* :mod:`~sarpath.tune.spacefile`: the YAML file that narrows it;
* :mod:`~sarpath.tune.score`: how a trial's flights are judged;
* :mod:`~sarpath.tune.flights`: flying a configuration through the bench;
* :mod:`~sarpath.tune.study`: storage, sampler, pruner and objective;
* :mod:`~sarpath.tune.evaluate`: the held-out evaluation against the defaults;
* :mod:`~sarpath.tune.report`: `tune.md` and Optuna's plots;
* :mod:`~sarpath.tune.preset`: preset files, written atomically.

Nothing is imported here, so `sarpath run --preset` reads a preset without
loading Optuna.
"""
