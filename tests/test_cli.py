"""The command line: outputs of a run, exit codes, one-line errors (never a traceback)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from fuzzynav.cli import main
from fuzzynav.io import load_scenario
from fuzzynav.runlog import atomic_open, load_run, save_run
from fuzzynav.simulate import run
from fuzzynav.trajectory import ARRAY_FIELDS

SMALL = """\
name: small
robots:
  - {name: R1, start: [0, 0], target: [30, 0]}
  - {name: R2, start: [30, 20], target: [0, 20]}
"""


def fuzzynav(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.fixture
def small(tmp_path: Path) -> Path:
    p = tmp_path / "small.yaml"
    p.write_text(SMALL)
    return p


def test_run_writes_the_run_directory_and_exits_0_on_success(small: Path, tmp_path: Path):
    out = tmp_path / "run"
    res = fuzzynav("run", str(small), "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "success" in res.stdout and "R1" in res.stdout and "arrived" in res.stdout
    for name in (
        "log.parquet",
        "obstacles.parquet",
        "metrics.json",
        "scenario.yaml",
        "config.yaml",
        "paths.png",
        "wheels.png",
    ):
        assert (out / name).is_file(), name
    assert not list(out.glob(".*.tmp"))  # no temporary files left behind
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["success"] is True
    assert [r["outcome"] for r in metrics["robots"]] == ["arrived", "arrived"]
    table = pq.read_table(out / "log.parquet")
    cols = set(table.column_names)
    assert {
        "t",
        "robot",
        "x",
        "y",
        "theta",
        "x_odom",
        "v_left",
        "v_right",
        "R",
        "Phi",
        "branch",
        "s0",
        "s15",
    } <= cols
    assert table.num_rows % 2 == 0


def test_run_exits_1_when_a_robot_does_not_arrive(tmp_path: Path):
    p = tmp_path / "short.yaml"
    p.write_text(
        "name: short\ntime_limit: 2\nrobots:\n  - {name: R1, start: [0, 0], target: [90, 0]}\n"
    )
    res = fuzzynav("run", str(p), "--out", str(tmp_path / "r"), "--no-figures", "--quiet")
    assert res.returncode == 1
    assert res.stdout == ""
    metrics = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert metrics["robots"][0]["outcome"] == "timed_out"


def test_saved_log_reads_back_identically(tmp_path: Path):
    traj = run(load_scenario("paper-dynamic"), seed=0)
    save_run(traj, tmp_path)
    back = load_run(tmp_path)
    for name in ARRAY_FIELDS:
        assert np.array_equal(getattr(traj, name), getattr(back, name), equal_nan=True), name
    assert back.events == traj.events
    assert back.scenario == traj.scenario and back.config == traj.config


def test_plot_redraws_from_a_saved_log(small: Path, tmp_path: Path):
    out = tmp_path / "run"
    assert fuzzynav("run", str(small), "--out", str(out), "--no-figures").returncode == 0
    assert not (out / "paths.png").exists()
    res = fuzzynav("plot", str(out))
    assert res.returncode == 0, res.stderr
    assert (out / "paths.png").stat().st_size > 10_000
    assert (out / "wheels.png").stat().st_size > 10_000


def test_atomic_open_never_leaves_a_half_written_file(tmp_path: Path):
    target = tmp_path / "metrics.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_open(target) as fh:
        fh.write("half of a new fi")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


@pytest.mark.parametrize(
    ("content", "args", "phrase"),
    [
        (None, ("run", "no/such/file.yaml"), "no/such/file.yaml"),
        (
            "name: x\nrobots:\n  - {name: R1, start: [0, 0], target: [9, 9], radus: 3}\n",
            ("check",),
            "did you mean 'radius'",
        ),
        ("name: x\nrobots: [\n", ("run",), "line"),
        (
            "name: x\nrobots:\n  - {name: R1, start: [.nan, 0], target: [9, 9]}\n",
            ("run",),
            "robots[0].start",
        ),
        (
            "name: x\nrobots:\n  - {name: R1, start: [0, 0], target: [9, 9], radius: -1}\n",
            ("run",),
            "robots[0].radius",
        ),
    ],
)
def test_bad_input_gives_one_line_and_exit_status_2(tmp_path, content, args, phrase):
    argv = list(args)
    if content is not None:
        p = tmp_path / "bad.yaml"
        p.write_text(content)
        argv.append(str(p))
    res = fuzzynav(*argv)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert phrase in lines[0]
    if content is not None:
        assert "bad.yaml" in lines[0]


def test_bad_config_and_bad_run_dir_exit_2(small: Path, tmp_path: Path):
    bad = tmp_path / "cfg.yaml"
    bad.write_text("navigator:\n  D_saf: 3\n")
    res = fuzzynav("run", str(small), "--config", str(bad))
    assert res.returncode == 2 and "did you mean 'D_safe'" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    res = fuzzynav("plot", str(tmp_path / "nothing"))
    assert res.returncode == 2 and "Traceback" not in res.stderr


def test_scenarios_check_and_controllers(capsys, tmp_path: Path):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in ("paper-no-obstacles", "paper-static", "paper-dynamic"):
        assert name in out
    assert main(["check", "paper-dynamic"]) == 0
    assert "4 moving" in capsys.readouterr().out
    assert main(["controllers", "show", "oa_flc"]) == 0
    assert "NB" in capsys.readouterr().out
    assert main(["controllers", "plot", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "oa_flc.png").is_file() and (tmp_path / "to_flc.png").is_file()


@pytest.mark.parametrize(
    ("args", "phrase"),
    [
        (("run", "paper-no-obstacles", "--seed", "-1"), "--seed: must be at least 0"),
        (("run",), "required: scenario"),
        (("frobnicate",), "invalid choice"),
    ],
)
def test_usage_errors_are_one_line_with_status_2(args, phrase):
    res = fuzzynav(*args)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and phrase in lines[0], res.stderr


def test_output_folder_that_is_a_file_is_refused_before_running(tmp_path: Path):
    f = tmp_path / "taken"
    f.write_text("keep me")
    res = fuzzynav("run", "paper-no-obstacles", "--out", str(f))
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        f"fuzzynav: error: {f}: --out: exists and is not a folder"
    ]
    assert f.read_text() == "keep me"


def test_run_files_get_ordinary_permissions(small: Path, tmp_path: Path):
    import os

    out = tmp_path / "run"
    assert fuzzynav("run", str(small), "--out", str(out), "--no-figures").returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    for f in out.iterdir():
        assert f.stat().st_mode & 0o777 == 0o666 & ~umask, f


def test_animate_frames_and_replay_commands(small: Path, tmp_path: Path):
    from PIL import Image

    from fuzzynav.plot.animate import frame_times

    out = tmp_path / "run"
    res = fuzzynav("run", str(small), "--out", str(out), "--no-figures", "--replay")
    assert res.returncode == 0, res.stderr
    assert (out / "replay.html").stat().st_size > 10_000
    res = fuzzynav("animate", str(out), "-o", str(tmp_path / "a.gif"), "--fps", "5", "--speed", "4")
    assert res.returncode == 0, res.stderr
    with Image.open(tmp_path / "a.gif") as gif:
        n_frames = gif.n_frames
    assert n_frames == len(frame_times(load_run(out), 5, 4.0))
    res = fuzzynav("frames", str(out), "--times", "0,2,4", "-o", str(tmp_path / "f.png"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "f.png").stat().st_size > 10_000
    bad = fuzzynav("frames", str(out), "--times", "0,9999")
    assert bad.returncode == 2 and "outside the run" in bad.stderr
    bad = fuzzynav("animate", str(out), "-o", str(tmp_path / "a.avi"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("flc", "phrase"), [("nope.yaml", "No such file"), ("broken.yaml", "invalid YAML")]
)
def test_bad_controller_file_in_a_config_is_one_line(small: Path, tmp_path: Path, flc, phrase):
    (tmp_path / "broken.yaml").write_text("name: [\n")
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"navigator:\n  oa_flc: {tmp_path / flc}\n")
    res = fuzzynav("run", str(small), "--config", str(cfg))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "navigator.oa_flc" in lines[0] and phrase in lines[0]


@pytest.mark.parametrize(
    ("name", "content", "phrase"),
    [
        ("nosuch", None, "unknown built-in fuzzy system 'nosuch'"),
        ("broken.yaml", "name: [\n", "invalid YAML"),
        ("missing.yaml", None, "no such file"),
    ],
)
def test_controllers_show_a_bad_name_or_file_is_one_line(tmp_path, name, content, phrase):
    if content is not None:
        (tmp_path / name).write_text(content)
    arg = str(tmp_path / name) if name.endswith(".yaml") else name
    for action in ("show", "plot"):
        res = fuzzynav("controllers", action, "oa_flc", arg, cwd=tmp_path)
        assert res.returncode == 2 and "Traceback" not in res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and arg in lines[0] and phrase in lines[0], res.stderr
        assert res.stdout == "" and not (tmp_path / "oa_flc.png").exists()


def test_controllers_show_writes_yaml_that_reads_back(tmp_path: Path):
    import os

    from fuzzynav.fuzzy.yaml_io import load_system

    env = {**os.environ, "COLUMNS": "40"}  # narrower than the longest YAML lines
    for name in ("oa_flc", "to_flc"):
        res = subprocess.run(
            [sys.executable, "-m", "fuzzynav.cli", "controllers", "show", name],
            capture_output=True, text=True, env=env,
        )  # fmt: skip
        assert res.returncode == 0, res.stderr
        assert max(len(line) for line in res.stdout.splitlines()) > 40
        mine = tmp_path / f"my_{name}.yaml"
        mine.write_text(res.stdout)
        assert load_system(mine) == load_system(name)
        again = fuzzynav("controllers", "show", str(mine))
        assert again.returncode == 0 and again.stdout == res.stdout


def test_names_print_literally_not_as_markup(tmp_path: Path):
    names = ["[/]", "[red]R1[/red]", ":smile:"]
    p = tmp_path / "odd.yaml"
    p.write_text(
        "name: '[bold]odd[/bold]'\nrobots:\n"
        f"  - {{name: '{names[0]}', start: [0, 0], target: [30, 0]}}\n"
        f"  - {{name: '{names[1]}', start: [30, 20], target: [0, 20]}}\n"
        f"  - {{name: '{names[2]}', start: [0, 60], target: [30, 60]}}\n"
    )
    out = tmp_path / "[red]out[/red]"
    res = fuzzynav("run", str(p), "--out", str(out))
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    for name in [*names, "[bold]odd[/bold]", f"{out}/"]:
        assert name in res.stdout, name
    assert load_run(out).robot_names == tuple(names)
    res = fuzzynav("plot", str(out))
    assert res.returncode == 0 and "[bold]odd[/bold]" in res.stdout and str(out) in res.stdout
