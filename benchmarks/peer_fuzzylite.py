"""pyfuzzylite worker for ``benchmarks/run.py``: ``python peer_fuzzylite.py < job.json``.

Runs under its own virtual environment (``benchmarks/.venvs/fuzzylite/``, made by
``peers.peer_python``), because pyfuzzylite pins numpy < 2 while fuzzynav uses numpy 2.
It therefore imports **nothing from fuzzynav**: the harness sends the controller as JSON
(``peers.system_spec``: each variable's ``Variable.to_dict()`` plus the rules one by
one), and this script builds a ``fuzzylite.Engine`` from it programmatically:

- a triangle ``(a, b, c)`` -> ``Triangle``; a trapezoid ``(a, b, c, d)`` -> ``Trapezoid``;
  a shoulder (a vertical edge, allowed only at the universe bound) -> ``Ramp`` (one
  vertical edge) or ``Rectangle`` (two). Inside the universe these are the same
  functions; the shoulders avoid fuzzylite's 0/0 branch for ``a == b``.
- a term of a periodic variable that crosses the seam (Phi's ``BK = (135, 180, 225)``) ->
  ``Discrete`` with the wrapped outline ``(-180, 1) (-135, 0) (135, 0) (180, 1)``, exactly
  as ``peers.simpful_system`` does; periodic input values are wrapped into ``[lo, hi)``
  here before they are set. Non-periodic inputs use ``lock_range=True`` (clamped to the
  universe, as fuzzynav does).
- Mamdani: conjunction ``Minimum``, implication ``Minimum``, activation ``General`` (every
  rule), aggregation ``Maximum``, defuzzifier ``Centroid(resolution)`` (midpoint rule
  over the output universe; the resolution comes from the job, default 1000, fuzzylite's
  own default). One fuzzylite rule per table cell, with one consequent per output.

Job (stdin, JSON): ``system`` (the spec), ``single`` (one input row), ``batch`` (rows),
``loop_rows`` (how many batch rows to evaluate one at a time), ``grid`` (rows),
``repeats`` and ``block`` (single decision: median over ``repeats`` blocks of ``block``
calls), ``vector_repeats`` (whole-batch calls timed), ``resolution``. Every measure has
one untimed warm-up call first; the looped batch is timed 3 times.

Result (stdout, JSON): ``single_s`` (time per single decision [s]: set the inputs,
``process()``, read the outputs), ``loop_s`` (per decision, looping one row at a time over
the first ``loop_rows`` rows of the batch), ``vector_s`` (per decision, one vectorised
``process()`` over the whole batch: pyfuzzylite 8 accepts numpy arrays as input values),
``grid_out`` (the outputs on ``grid``, vectorised path), ``loop_out`` (the looped outputs,
to check they equal the vectorised ones), versions.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import fuzzylite as fl
import numpy as np


def _name(prefix: str, name: str) -> str:
    # fuzzynav reuses names across variables (R is an input and a term of Phi): prefix them
    return f"{prefix}_{name}"


def _term(name: str, params: list[float], var: dict[str, Any]) -> fl.Term:
    """The fuzzylite term equal to fuzzynav's ``params`` on ``var``'s universe."""
    lo, hi = (float(u) for u in var["universe"])
    p = [float(v) for v in params]
    a, b, c, d = (p[0], p[1], p[1], p[2]) if len(p) == 3 else (p[0], p[1], p[2], p[3])
    tname = _name("t", name)
    if var.get("periodic", False) and (a < lo or d > hi):
        period = hi - lo
        peak = 0.5 * (b + c)

        def mu(x: float) -> float:
            # membership at the representative of x nearest to the peak
            u = peak + ((x - peak + period / 2) % period - period / 2)
            rise = 1.0 if a == b else min(max((u - a) / (b - a), 0.0), 1.0)
            fall = 1.0 if c == d else min(max((d - u) / (d - c), 0.0), 1.0)
            return 0.0 if u < a or u > d else min(rise, fall)

        xs = sorted({lo, hi, *((v - lo) % period + lo for v in (a, b, c, d))})
        xy = [v for x in xs for v in (x, mu(x))]
        return fl.Discrete(tname, xy)
    left, right = a == b, c == d  # vertical edges (only at lo / hi: shoulders)
    if left and right:
        return fl.Rectangle(tname, a, d)
    if left:
        return fl.Ramp(tname, d, c)  # 1 on [lo, c], falls to 0 at d
    if right:
        return fl.Ramp(tname, a, b)  # rises from a to 1 at b, 1 up to hi
    if len(p) == 3:
        return fl.Triangle(tname, a, b, d)
    return fl.Trapezoid(tname, a, b, c, d)


def build_engine(spec: dict[str, Any], resolution: int) -> fl.Engine:
    """A Mamdani ``fuzzylite.Engine`` with the terms and rules of ``spec``."""
    inputs = [
        fl.InputVariable(
            name=_name("x", v["name"]),
            minimum=float(v["universe"][0]),
            maximum=float(v["universe"][1]),
            lock_range=not v.get("periodic", False),
            terms=[_term(n, p, v) for n, p in v["terms"].items()],
        )
        for v in spec["inputs"]
    ]
    outputs = [
        fl.OutputVariable(
            name=_name("x", v["name"]),
            minimum=float(v["universe"][0]),
            maximum=float(v["universe"][1]),
            lock_range=False,
            lock_previous=False,
            default_value=fl.nan,
            aggregation=fl.Maximum(),
            defuzzifier=fl.Centroid(resolution),
            terms=[_term(n, p, v) for n, p in v["terms"].items()],
        )
        for v in spec["outputs"]
    ]
    texts = []
    for rule in spec["rules"]:
        cond = " and ".join(
            f"{_name('x', v['name'])} is {_name('t', t)}"
            for v, t in zip(spec["inputs"], rule["if"], strict=True)
        )
        then = " and ".join(
            f"{_name('x', v['name'])} is {_name('t', t)}"
            for v, t in zip(spec["outputs"], rule["then"], strict=True)
        )
        texts.append(f"if {cond} then {then}")
    block = fl.RuleBlock(
        name="rules",
        conjunction=fl.Minimum(),
        disjunction=fl.Maximum(),
        implication=fl.Minimum(),
        activation=fl.General(),
        rules=[fl.Rule.create(t) for t in texts],
    )
    return fl.Engine(
        name=spec["name"],
        input_variables=inputs,
        output_variables=outputs,
        rule_blocks=[block],
    )


class Decider:
    """Evaluates input rows with an engine; periodic inputs are wrapped first."""

    def __init__(self, spec: dict[str, Any], engine: fl.Engine) -> None:
        self.engine = engine
        self.inputs = engine.input_variables
        self.outputs = engine.output_variables
        self.wrap = [
            (float(v["universe"][0]), float(v["universe"][1]) - float(v["universe"][0]))
            if v.get("periodic", False)
            else None
            for v in spec["inputs"]
        ]

    def _wrap(self, i: int, x: Any) -> Any:
        w = self.wrap[i]
        return x if w is None else (x - w[0]) % w[1] + w[0]

    def one(self, row: list[float]) -> list[float]:
        """One decision: set each input (a float), ``process()``, read each output."""
        for i, (var, x) in enumerate(zip(self.inputs, row, strict=True)):
            var.value = self._wrap(i, float(x))
        self.engine.process()
        return [float(v.value) for v in self.outputs]

    def many(self, rows: np.ndarray) -> np.ndarray:
        """All rows in one vectorised ``process()`` (numpy arrays as input values)."""
        for i, var in enumerate(self.inputs):
            var.value = self._wrap(i, rows[:, i])
        self.engine.process()
        return np.column_stack([np.asarray(v.value, dtype=float) for v in self.outputs])


def median_time(
    fn: Callable[[], Any], repeats: int, warmup: Callable[[], Any] | None = None
) -> float:
    """Median wall time [s] of ``fn()`` over ``repeats`` calls, after one warm-up call
    (of ``warmup`` if given, else of ``fn``)."""
    (warmup or fn)()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    job = json.load(sys.stdin)
    spec = job["system"]
    resolution = int(job.get("resolution", 1000))
    d = Decider(spec, build_engine(spec, resolution))
    repeats, block = int(job["repeats"]), int(job["block"])
    single = [float(v) for v in job["single"]]
    batch = np.asarray(job["batch"], dtype=float)
    sub = batch[: int(job["loop_rows"])]
    grid = np.asarray(job["grid"], dtype=float)

    def single_block() -> None:
        for _ in range(block):
            d.one(single)

    single_s = median_time(single_block, repeats) / block
    loop_s = median_time(lambda: [d.one(list(r)) for r in sub], 3) / len(sub)
    vector_s = median_time(
        lambda: d.many(batch), int(job["vector_repeats"]), warmup=lambda: d.many(sub)
    ) / len(batch)
    loop_out = [d.one(list(r)) for r in sub]
    grid_out = d.many(grid)
    from importlib.metadata import version

    json.dump(
        {
            "single_s": single_s,
            "loop_s": loop_s,
            "loop_rows": len(sub),
            "vector_s": vector_s,
            "vector_rows": len(batch),
            "loop_out": loop_out,
            "loop_vs_vector": float(np.abs(np.array(loop_out) - d.many(sub)).max()),
            "grid_out": grid_out.tolist(),
            "resolution": resolution,
            "pyfuzzylite": version("pyfuzzylite"),
            "numpy": np.__version__,
        },
        sys.stdout,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
