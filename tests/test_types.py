"""src/ type-checks clean under mypy with the pydantic plugin (config: pyproject.toml)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_mypy():
    # `python -m mypy` with no arguments reads [tool.mypy] of pyproject.toml: the pydantic
    # plugin, `files = ["src/fuzzynav"]` and the ignores for untyped third-party packages
    res = subprocess.run(
        [sys.executable, "-m", "mypy"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout + res.stderr
