"""``fuzzynav tune``: CMA-ES over a navigator's fuzzy controllers, stored and resumable.

- :mod:`fuzzynav.tune.space`: search spaces (membership functions, gains, both) that map
  every real vector to a valid :class:`~fuzzynav.tune.space.Candidate`;
- :mod:`fuzzynav.tune.objective`: the objective (lower is better) and the evaluation of
  one candidate on a set of worlds;
- :mod:`fuzzynav.tune.search`: the seeded CMA-ES driver;
- :mod:`fuzzynav.tune.runner`: the generation loop (ask, evaluate on a process pool or
  a Dask cluster, store, tell) and the held-out runs;
- :mod:`fuzzynav.tune.store`: the SQLite database of the settings and every evaluation;
- :mod:`fuzzynav.tune.holdout`: the tuned against the untuned controller on held-out
  seeds, with paired bootstrap intervals;
- :mod:`fuzzynav.tune.command`: the command line.

``docs/tuning.md`` describes the whole.
"""
