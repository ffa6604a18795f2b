"""The figures of docs/tuning.md: tuned membership functions drawn over the originals.

``python scripts/tuning_figures.py [examples/tuned] [docs/figures/tuning]`` reads the
controller folders that ``fuzzynav tune --out`` wrote (``fuzzy/``, ``fuzzy-plus/``), and
for each writes ``<folder>-memberships.png``: every system the tuned configuration names
by file, over the packaged system of the same role
(:func:`fuzzynav.plot.fuzzy.comparison_figure`).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from fuzzynav.config import SYSTEM_FIELDS, names_a_file
from fuzzynav.fuzzy import load_system
from fuzzynav.io import load_config
from fuzzynav.plot.fuzzy import comparison_figure


def main() -> None:
    src = Path(sys.argv[1] if len(sys.argv) > 1 else "examples/tuned")
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "docs/figures/tuning")
    out.mkdir(parents=True, exist_ok=True)
    for folder in sorted(p for p in src.iterdir() if p.is_dir()):
        configs = [p for p in folder.glob("*.yaml") if p.stem not in SYSTEM_FIELDS]
        config = load_config(configs[0])
        roles = [r for r in SYSTEM_FIELDS if names_a_file(getattr(config.navigator, r))]
        tuned = [load_system(getattr(config.navigator, r)) for r in roles]
        original = [load_system(r) for r in roles]
        fig = comparison_figure(
            tuned, original, title=f"{folder.name}: tuned (solid) over the original (dashed)"
        )
        path = out / f"{folder.name}-memberships.png"
        fig.savefig(path, dpi=90)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
