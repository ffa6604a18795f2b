"""How fragile is fuzzy-plus? The three paper scenarios over a 3^4 grid of its parameters.

The equivalent, for the new navigator, of ``scripts/tune_grid.py``'s 81 neighbouring
settings of the paper's: each of four parameters of :class:`PlusParams` at 0.8, 1 and
1.2 times its default (``margin``, ``horizon``, ``turn_gain``, ``manners_margin``),
and the three paper scenarios (``paper-no-obstacles``, ``paper-static``,
``paper-dynamic``) on the default configuration, seed 0. A setting succeeds when all
three runs succeed. Usage::

    python scripts/plus_robustness.py [--workers 2] [--config default]

Prints the number of settings that succeed on each scenario and on all three, and the
settings that fail.
"""

from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from fuzzynav.controllers.plus import PlusParams

SCENARIOS = ("paper-no-obstacles", "paper-static", "paper-dynamic")
FIELDS = ("margin", "horizon", "turn_gain", "manners_margin")
FACTORS = (0.8, 1.0, 1.2)


def settings() -> list[dict[str, float]]:
    """The 81 settings, as overrides of the defaults."""
    base = PlusParams()
    return [
        {f: getattr(base, f) * k for f, k in zip(FIELDS, ks, strict=True)}
        for ks in itertools.product(FACTORS, repeat=len(FIELDS))
    ]


def _run(args: tuple[dict[str, float], str, str]) -> tuple[bool, ...]:
    overrides, config_name, _ = args
    from fuzzynav.controllers.plus import PlusNavigator
    from fuzzynav.io import load_config, load_scenario
    from fuzzynav.metrics import summarize
    from fuzzynav.simulate import run

    cfg = load_config(config_name)
    params = replace(PlusParams(), **overrides)
    out = []
    for name in SCENARIOS:
        nav = PlusNavigator.builtin(cfg, params)
        traj = run(load_scenario(name), cfg, seed=0, controller=nav)
        out.append(bool(summarize(traj)["success"]))
    return tuple(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--config", default="default")
    a = ap.parse_args()
    grid = settings()
    with ProcessPoolExecutor(a.workers) as pool:
        results = list(pool.map(_run, [(s, a.config, "") for s in grid]))
    for i, name in enumerate(SCENARIOS):
        print(f"{name:20} {sum(r[i] for r in results):3d} / {len(grid)}")
    print(f"{'all three':20} {sum(all(r) for r in results):3d} / {len(grid)}")
    for s, r in zip(grid, results, strict=True):
        if not all(r):
            shown = ", ".join(f"{k}={v:g}" for k, v in s.items())
            print("fails:", "".join("1" if x else "0" for x in r), shown)


if __name__ == "__main__":
    main()
