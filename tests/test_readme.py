"""The README's Python examples run as written, and its commands are what CI runs."""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_readme_python_blocks_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 2
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "runs" / "mine" / "log.parquet").is_file()
    assert (tmp_path / "my_oa.yaml").is_file()


def test_ci_runs_exactly_the_readme_test_command():
    commands = re.findall(r"```bash\n(.*?)\n```", README, flags=re.S)
    assert len(commands) >= 2
    test_command = commands[1].strip()
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci
    # and the command installs the test dependencies and runs pytest
    make = (ROOT / "Makefile").read_text()
    target = make.split("\ntest:\n", 1)[1].split("\n\n", 1)[0]
    assert "install-test-deps.sh" in target and ".[test]" in target
    assert "python3 -m pytest" in target
    assert os.access(ROOT / ".ci" / "run", os.X_OK)


def test_readme_scenario_example_is_valid(tmp_path):
    from fuzzynav.io import load_scenario

    yaml_block = re.findall(r"```yaml\n(.*?)```", README, flags=re.S)[0]
    p = tmp_path / "crossing.yaml"
    p.write_text(yaml_block)
    assert load_scenario(p).name == "crossing"
