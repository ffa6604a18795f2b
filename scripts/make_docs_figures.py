"""Regenerate the figures in docs/figures and print the outcome tables of docs/results.md.

Usage::

    python scripts/make_docs_figures.py [--out docs/figures]

Runs the three paper scenarios on the default and the paper-literal configurations
(noise off, seed 0), writes their path graphs and wheel-speed figures, and the
controllers' membership functions and control surfaces.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from fuzzynav.fuzzy import load_system
from fuzzynav.io import load_config, load_scenario
from fuzzynav.plot.fuzzy import controller_figure
from fuzzynav.plot.run import run_figures
from fuzzynav.simulate import run

SCENARIOS = ("paper-no-obstacles", "paper-static", "paper-dynamic")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for config_name, suffix in (("default", ""), ("paper-literal", "-literal")):
        config = load_config(config_name)
        print(f"\n### {config_name}\n")
        print(
            "| scenario | robot | outcome | time to goal [s] | path ratio "
            "| min clearance | OA time |"
        )
        print("|---|---|---|---|---|---|---|")
        for name in SCENARIOS:
            traj = run(load_scenario(name), config)
            for kind, fig in run_figures(traj).items():
                fig.savefig(out / f"{name}{suffix}-{kind}.png", dpi=110)
            for r in traj.metrics()["robots"]:
                col = r["collision"]
                outcome = r["outcome"] + (f" ({col['with']} at {col['time']:.1f} s)" if col else "")
                ttg = "–" if r["time_to_goal"] is None else f"{r['time_to_goal']:.1f}"
                clear = "–" if r["min_clearance"] is None else f"{r['min_clearance']:.2f}"
                print(
                    f"| {name} | {r['name']} | {outcome} | {ttg} | {r['path_ratio']:.2f} | "
                    f"{clear} | {100 * r['oa_fraction']:.0f} % |"
                )
    for system in ("oa_flc", "to_flc"):
        controller_figure(load_system(system)).savefig(out / f"{system}.png", dpi=100)


if __name__ == "__main__":
    main()
