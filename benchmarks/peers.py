"""Peer implementations of a fuzzynav :class:`~fuzzynav.fuzzy.FuzzySystem`, for benchmarking.

Both peers are built programmatically from *our* definition (variables, terms, rule
tables), so they evaluate identical membership functions and rules:

- :func:`skfuzzy_simulation` -- ``skfuzzy.control.ControlSystemSimulation``. scikit-fuzzy
  works on sampled universes; the steps are in :data:`SK_STEP` (inputs) and
  :data:`SK_OUT_STEP` (outputs). A periodic input's terms are evaluated at the wrapped
  representative nearest to the term's peak, so Phi's ``BK = (135, 180, 225)`` becomes
  the max of the two half-triangles at +-180.
- :func:`simpful_system` -- ``simpful.FuzzySystem`` with Mamdani inference (min AND,
  min implication, max aggregation, simpful's own sampled centroid). Terms are given as
  piecewise-linear point lists, so shoulders and the wrapped ``BK`` (one polyline
  ``1 at -180 -> 0 at -135 ... 0 at 135 -> 1 at 180``) are exact. simpful allows one
  consequent per rule, so each table cell gives one rule per output. Names are prefixed
  (``x_`` for variables, ``t_`` for terms) because fuzzynav reuses names across
  variables (``R`` is both an input and a term of Phi).

Two more peers run in **separate processes** (workers that import nothing from fuzzynav),
fed with JSON made here from our own definitions:

- :func:`system_spec` -- the JSON form of a :class:`~fuzzynav.fuzzy.FuzzySystem` for
  ``peer_fuzzylite.py`` (pyfuzzylite pins numpy < 2, so it runs under its own virtual
  environment, made once by :func:`peer_python`).
- :func:`irsim_scene` -- the JSON form of a scenario + configuration for ``peer_irsim.py``.
- :func:`run_worker` -- run a worker with a JSON job on stdin; its last stdout line is the
  JSON result.

Nothing here is imported from ``tests/``.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np

from fuzzynav.config import Config
from fuzzynav.fuzzy import FuzzySystem
from fuzzynav.fuzzy.system import Term, Variable
from fuzzynav.scenario import Scenario

HERE = Path(__file__).resolve().parent
#: Cached virtual environments of the peers that cannot share ours (git-ignored).
VENVS = HERE / ".venvs"
#: pip requirements of each peer environment under :data:`VENVS`.
PEER_REQUIREMENTS: dict[str, tuple[str, ...]] = {"fuzzylite": ("pyfuzzylite>=8,<9",)}
_READY = ".fuzzynav-bench-ready"  # written last; holds the requirements it was made for

#: scikit-fuzzy input universe sampling steps, per variable name [variable unit].
SK_STEP = {"R": 0.01, "Phi": 0.5, "D": 0.05, "Psi": 0.5}
#: scikit-fuzzy output universe sampling step [output unit] (4001 points on [-1, 1]).
SK_OUT_STEP = 0.0005


def _wrap(x: np.ndarray, period: float) -> np.ndarray:
    return (np.asarray(x) + period / 2) % period - period / 2


def _membership(u: np.ndarray, term: Term, var: Variable) -> np.ndarray:
    """Membership of ``term`` on the sample points ``u`` (periodic terms wrap)."""
    x = term.peak + _wrap(u - term.peak, var.period) if var.periodic else np.asarray(u)
    a, b, c, d = term.vertices
    rise = np.ones_like(x) if a == b else np.clip((x - a) / (b - a), 0.0, 1.0)
    fall = np.ones_like(x) if c == d else np.clip((d - x) / (d - c), 0.0, 1.0)
    mu = np.minimum(rise, fall)
    return np.where((x < a) | (x > d), 0.0, mu)


def _universe(var: Variable, step: float) -> np.ndarray:
    lo, hi = var.universe
    n = round((hi - lo) / step) + 1
    return np.linspace(lo, hi, n)


def skfuzzy_simulation(system: FuzzySystem) -> Any:
    """A ``ControlSystemSimulation`` equal to ``system`` up to universe sampling."""
    from skfuzzy import control as ctrl

    ants = []
    for var in system.inputs:
        a = ctrl.Antecedent(_universe(var, SK_STEP[var.name]), var.name)
        for t in var.terms:
            a[t.name] = _membership(a.universe, t, var)
        ants.append(a)
    cons = []
    for var in system.outputs:
        c = ctrl.Consequent(_universe(var, SK_OUT_STEP), var.name, defuzzify_method="centroid")
        for t in var.terms:
            c[t.name] = _membership(c.universe, t, var)
        cons.append(c)
    tables = [system.table(o) for o in range(len(system.outputs))]
    rules = []
    for idx in product(*(range(len(v.terms)) for v in system.inputs)):
        antecedent = ants[0][system.inputs[0].terms[idx[0]].name]
        for a, v, i in zip(ants[1:], system.inputs[1:], idx[1:], strict=True):
            antecedent = antecedent & a[v.terms[i].name]
        consequents = [c[str(tables[o][idx])] for o, c in enumerate(cons)]
        rules.append(ctrl.Rule(antecedent, consequents))
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)


def _points(term: Term, var: Variable) -> list[list[float]]:
    """Piecewise-linear outline of ``term`` over ``var.universe`` (wrapping if periodic)."""
    lo, hi = var.universe
    a, b, c, d = term.vertices
    if var.periodic and (a < lo or d > hi):
        xs = np.unique(np.concatenate([[lo, hi], (np.array([a, b, c, d]) - lo) % var.period + lo]))
        return [[float(x), float(_membership(np.array([x]), term, var)[0])] for x in xs]
    pts = [[a, 0.0], [b, 1.0], [c, 1.0], [d, 0.0]]
    if a == b:
        pts = pts[1:]
    if c == d:
        pts = pts[:-1]
    out: list[list[float]] = []
    for p in pts:
        if not out or out[-1] != p:
            out.append(p)
    return out


def simpful_system(system: FuzzySystem) -> Any:
    """A ``simpful.FuzzySystem`` with the same terms and rules (Mamdani)."""
    import simpful as sf

    fs = sf.FuzzySystem(show_banner=False, verbose=False)
    for var in (*system.inputs, *system.outputs):
        sets = [sf.FuzzySet(points=_points(t, var), term=f"t_{t.name}") for t in var.terms]
        lo, hi = var.universe
        fs.add_linguistic_variable(
            f"x_{var.name}", sf.LinguisticVariable(sets, universe_of_discourse=[lo, hi])
        )
    rules = []
    for o, out in enumerate(system.outputs):
        table = system.table(o)
        for idx in product(*(range(len(v.terms)) for v in system.inputs)):
            conds = " AND ".join(
                f"(x_{v.name} IS t_{v.terms[i].name})"
                for v, i in zip(system.inputs, idx, strict=True)
            )
            rules.append(f"IF {conds} THEN (x_{out.name} IS t_{table[idx]})")
    fs.add_rules(rules)
    return fs


def simpful_decide(fs: Any, system: FuzzySystem, x: np.ndarray) -> np.ndarray:
    """One decision with simpful: ``x`` is one input row; returns the output row."""
    for v, xi in zip(system.inputs, x, strict=True):
        fs.set_variable(f"x_{v.name}", float(xi), verbose=False)
    res = fs.Mamdani_inference([f"x_{v.name}" for v in system.outputs], verbose=False)
    return np.array([res[f"x_{v.name}"] for v in system.outputs])


def skfuzzy_decide(sim: Any, system: FuzzySystem, x: np.ndarray) -> np.ndarray:
    """One decision with scikit-fuzzy: ``x`` is one input row; returns the output row."""
    for v, xi in zip(system.inputs, x, strict=True):
        sim.input[v.name] = float(xi)
    sim.compute()
    return np.array([sim.output[v.name] for v in system.outputs])


# -- peers in other processes ---------------------------------------------------------------


def system_spec(system: FuzzySystem) -> dict[str, Any]:
    """JSON-ready definition of ``system`` for a worker that cannot import fuzzynav.

    Returns ``{"name", "inputs", "outputs", "rules"}``: each variable is its
    :meth:`~fuzzynav.fuzzy.system.Variable.to_dict` (name, unit, universe, ``periodic``,
    terms as name -> ``[a, b, c]`` or ``[a, b, c, d]``, in the variable's unit), and
    ``rules`` lists every rule (C order over the tables) as
    ``{"if": [one input term name per input], "then": [one output term name per output]}``.
    """
    tables = [system.table(o) for o in range(len(system.outputs))]
    rules = [
        {
            "if": [v.terms[i].name for v, i in zip(system.inputs, idx, strict=True)],
            "then": [str(t[idx]) for t in tables],
        }
        for idx in product(*(range(len(v.terms)) for v in system.inputs))
    ]
    return {
        "name": system.name,
        "inputs": [v.to_dict() for v in system.inputs],
        "outputs": [v.to_dict() for v in system.outputs],
        "rules": rules,
    }


def irsim_scene(scenario: Scenario, config: Config, ticks: int) -> dict[str, Any]:
    """JSON-ready description of ``scenario`` for ``peer_irsim.py``.

    Positions in units (world frame), headings in radians (world frame, CCW from +x),
    speeds in units/s (moving-obstacle ``speeds`` are per segment, already multiplied by
    ``v_max``; a 2-vertex path has two segments, there and back), ``sensor_range`` in
    units from the robot's *surface* (SPEC §3), ``accel_max`` in units/s² per wheel.
    Scenarios with walls or polygon obstacles are refused (ValueError): the benchmark scene
    ``paper-dynamic`` has neither.
    """
    if scenario.all_walls():
        raise ValueError(f"{scenario.name}: walls and polygons are not translated to IR-SIM")
    rp = config.robot
    return {
        "name": scenario.name,
        "dt": config.dt,
        "ticks": int(ticks),
        "width": scenario.arena.width,
        "height": scenario.arena.height,
        "v_max": rp.v_max,
        "wheel_base": rp.wheel_base,
        "accel_max": rp.accel_max if math.isfinite(rp.accel_max) else math.inf,
        "goal_tolerance": config.navigator.goal_tolerance,
        "sensor_range": config.sensors.range,
        "beams": 16,
        "robots": [
            {
                "name": r.name,
                "start": list(r.start),
                "target": list(r.target),
                "heading": r.initial_heading_rad,
                "radius": r.radius,
            }
            for r in scenario.robots
        ],
        "static": [
            {"name": o.name, "center": list(o.center), "radius": o.radius}
            for o in scenario.static_obstacles
        ],
        "moving": [
            {
                "name": o.name,
                "radius": o.radius,
                "vertices": [list(v) for v in o.vertices],
                "speeds": [s * rp.v_max for s in o.segment_speeds()],
            }
            for o in scenario.moving_obstacles
        ],
    }


def peer_python(name: str) -> Path:
    """The Python of peer environment ``name`` (``benchmarks/.venvs/<name>``), made once.

    On first use (or when :data:`PEER_REQUIREMENTS` changed) this runs
    ``python -m venv benchmarks/.venvs/<name>`` with the harness's interpreter, then
    ``pip install`` of the requirements in it (network or pip cache needed), and writes a
    marker last, so an interrupted build is redone. Raises RuntimeError if pip fails.
    """
    reqs = PEER_REQUIREMENTS[name]
    venv = VENVS / name
    python = venv / "bin" / "python"
    ready = venv / _READY
    wanted = "\n".join(reqs) + "\n"
    if python.exists() and ready.exists() and ready.read_text() == wanted:
        return python
    if venv.exists():
        shutil.rmtree(venv)
    print(f"  making {venv} (once): venv + pip install {' '.join(reqs)}", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *reqs],
        capture_output=True,
        text=True,
    )
    if pip.returncode != 0:
        tail = (pip.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"pip install {' '.join(reqs)} into {venv} failed: {tail}")
    ready.write_text(wanted)
    return python


def run_worker(python: str | Path, script: Path, job: dict[str, Any]) -> dict[str, Any]:
    """Run ``python script`` with ``job`` as JSON on stdin; return its last stdout line, parsed.

    Raises RuntimeError with the worker's last stderr line if it fails.
    """
    proc = subprocess.run(
        [str(python), str(script)], input=json.dumps(job), capture_output=True, text=True
    )
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise RuntimeError(f"{script.name} failed (exit {proc.returncode}): {tail}")
    return json.loads(lines[-1])
