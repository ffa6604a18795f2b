"""Copy a tuned controller's fuzzy systems into the package as built-in systems.

``python scripts/package_tuned.py DIR SUFFIX --note TEXT`` reads every fuzzy system that
the configuration ``DIR/*.yaml`` written by ``fuzzynav tune --out DIR`` names, and writes
each to ``src/fuzzynav/data/controllers/<role><SUFFIX>.yaml`` with that name and a
description that says where it came from (``TEXT``). The breakpoints are copied bit for
bit (``dump_system`` writes ``repr`` floats). How ``fuzzy-tuned`` was made:
``python scripts/package_tuned.py <tune out folder> _tuned --note "..."`` (docs/tuning.md).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from fuzzynav.config import SYSTEM_FIELDS, names_a_file
from fuzzynav.fuzzy import dump_system, load_system
from fuzzynav.io import load_config

HERE = Path(__file__).resolve().parents[1] / "src" / "fuzzynav" / "data" / "controllers"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("suffix")
    ap.add_argument("--note", required=True)
    args = ap.parse_args()
    configs = [p for p in sorted(args.folder.glob("*.yaml")) if p.stem not in SYSTEM_FIELDS]
    if len(configs) != 1:
        raise SystemExit(f"{args.folder}: expected one configuration, found {configs}")
    config = load_config(configs[0])
    for role in SYSTEM_FIELDS:
        source = getattr(config.navigator, role)
        if not names_a_file(source):
            continue
        system = load_system(source)
        original = load_system(role)
        name = f"{role}{args.suffix}"
        description = f"{original.description.rstrip()} {args.note}".strip()
        packaged = dataclasses.replace(system, name=name, description=description)
        out = HERE / f"{name}.yaml"
        out.write_text(dump_system(packaged), encoding="utf-8")
        assert load_system(name) == packaged
        print(f"wrote {out}")


if __name__ == "__main__":
    main()
