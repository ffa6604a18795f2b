"""The benchmark: suites of seeded scenarios, a resumable runner, a SQLite store.

- :mod:`fuzzynav.bench.suite`: a suite YAML file expanded into tasks
  (family, parameters, seed, planner), each with a stable key;
- :mod:`fuzzynav.bench.store`: the results database (one committed row per run);
- :mod:`fuzzynav.bench.runner`: :func:`~fuzzynav.bench.runner.run_task` (one run, pure) and
  :func:`~fuzzynav.bench.runner.run_bench` (a process pool or a Dask cluster);
- :mod:`fuzzynav.bench.command`: the ``fuzzynav bench`` command.

Importing this package imports none of them (the command line stays quick to start).
"""
