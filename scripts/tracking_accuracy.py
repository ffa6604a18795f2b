"""Accuracy of the body tracks (fuzzynav.perception) beside the SPEC §6 estimate.

Runs the scripted encounters of :mod:`fuzzynav.bench.tracking` (a robot driving straight
past one moving body: head-on, crossing, overtaking, another robot) and a few scenarios
of the ``moving``, ``random-walk``, ``polygons`` and ``corridor`` families (seeds >= 1000,
the paper's navigator
driving), each without and with sensor noise; runs a :class:`~fuzzynav.perception.Tracker`
over every log and prints a markdown table of the errors against the true bodies (in
each robot's odometry frame), after a body has been in view for 1 s:

- ``matched``: fraction of the evaluated (robot, body, tick) samples with a confirmed
  body track within 6 units of the body's centre;
- position and velocity errors of that track [units, units/s], median and 90th
  percentile; its velocity direction error [deg] (bodies faster than 0.5 units/s);
- the SPEC §6 estimate ``v_o = (p2 - p1) / dt`` of the sensor nearest the body (seen on
  both ticks): its velocity error and its direction error, on the same samples;
- over all echoes: the fraction of the echoes from static bodies (disks, walls, polygon
  edges, stopped robots) that ``Tracker.moving_beams`` marks as moving (an occupancy map
  would skip them), and the fraction of the echoes from moving bodies it marks.

    python scripts/tracking_accuracy.py            # about a minute
    python scripts/tracking_accuracy.py --seeds 5
    python scripts/tracking_accuracy.py --param flat_margin=4 --param line_ratio=0.05
"""

from __future__ import annotations

import argparse

import numpy as np

from fuzzynav.bench.tracking import ConstantWheels, Errors, encounter, evaluate
from fuzzynav.config import Config
from fuzzynav.families import generate
from fuzzynav.perception import TrackerParams
from fuzzynav.simulate import run


def _q(a: np.ndarray, q: float) -> str:
    a = a[np.isfinite(a)]
    return f"{np.percentile(a, q):.2f}" if a.size else "-"


def _row(name: str, noise: float, e: Errors) -> str:
    cells = [
        name,
        f"{noise:g}",
        str(e.matched.size),
        f"{e.matched.mean():.2f}" if e.matched.size else "-",
        f"{_q(e.position, 50)} / {_q(e.position, 90)}",
        f"{_q(e.velocity, 50)} / {_q(e.velocity, 90)}",
        f"{_q(e.direction, 50)} / {_q(e.direction, 90)}",
        f"{_q(e.spec_velocity, 50)} / {_q(e.spec_velocity, 90)}",
        f"{_q(e.spec_direction, 50)} / {_q(e.spec_direction, 90)}",
        f"{e.beams[1] / max(e.beams[0], 1):.3f} of {e.beams[0]}",
        f"{e.beams[3] / max(e.beams[2], 1):.2f} of {e.beams[2]}",
    ]
    return "| " + " | ".join(cells) + " |"


def _concat(errors: list[Errors]) -> Errors:
    return Errors(
        **{k: np.concatenate([getattr(e, k) for e in errors]) for k in Errors.__dataclass_fields__}
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3, help="family seeds 1000 ..")
    ap.add_argument("--noise", type=float, nargs="+", default=[0.0, 0.3])
    ap.add_argument(
        "--param", action="append", default=[], metavar="NAME=VALUE",
        help="a TrackerParams field (a number), repeatable",
    )  # fmt: skip
    args = ap.parse_args()
    defaults = TrackerParams()
    overrides = {
        k: type(getattr(defaults, k))(float(v)) for k, v in (p.split("=", 1) for p in args.param)
    }
    print(
        "| case | noise | samples | matched | position err med / p90 "
        "| velocity err med / p90 | direction err med / p90 [deg] "
        "| §6 velocity err med / p90 | §6 direction err med / p90 [deg] "
        "| static echoes marked moving | moving echoes marked moving |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for noise in args.noise:
        cfg = Config(sensors={"noise": noise})
        params = TrackerParams(
            beam_half_angle=cfg.sensors.beam_half_angle, range_sigma=noise, **overrides
        )
        for kind in ("head-on", "crossing", "overtaking", "robot"):
            traj = run(encounter(kind), cfg, controller=ConstantWheels((0.5, 0.5)))
            print(_row(f"encounter {kind}", noise, evaluate(traj, params)))
        for family, fam_params in (
            ("moving", {"n": 4, "m": 4}),
            ("random-walk", {"n": 4, "m": 4}),
            ("polygons", {"n": 4}),
            ("corridor", {"n": 4}),
        ):
            errs = []
            for seed in range(1000, 1000 + args.seeds):
                scenario = generate(family, seed=seed, **fam_params)
                traj = run(scenario, cfg, controller="fuzzy")
                errs.append(evaluate(traj, params))
            label = " ".join(f"{k}{v}" for k, v in fam_params.items())
            print(_row(f"{family} {label}, seeds 1000-{999 + args.seeds}", noise, _concat(errs)))


if __name__ == "__main__":
    main()
