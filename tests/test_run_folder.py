"""A run folder is written as a unit: never two runs mixed, never half a run in place.

The kill tests kill a real ``fuzzynav run`` subprocess with SIGKILL at several points of
its writing; the disk tests mount a small tmpfs (root only; skipped otherwise).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from fuzzynav.cli import main
from fuzzynav.errors import InputError
from fuzzynav.io import load_scenario
from fuzzynav.runlog import RUN_FILES, load_run, run_folder, save_run, write_run
from fuzzynav.simulate import run

SMALL = """\
name: small
robots:
  - {name: R1, start: [0, 0], target: [30, 0]}
  - {name: R2, start: [30, 20], target: [0, 20]}
"""

#: A run that would take many minutes to simulate: an error that comes back at once
#: was found before the simulation (the subprocess timeout fails the test otherwise).
ENDLESS = """\
name: endless
arena: {width: 1000000, height: 100}
time_limit: 1000000
robots:
  - {name: R1, start: [10, 50], target: [999990, 50]}
"""


def fuzzynav(*args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def one_line(res: subprocess.CompletedProcess[str]) -> str:
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    return lines[0]


def leftovers(folder: Path) -> list[Path]:
    """Hidden staging folders of the run folder ``folder``."""
    return sorted(folder.parent.glob(f".{folder.name}.*"))


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def small(tmp_path: Path) -> Path:
    p = tmp_path / "small.yaml"
    p.write_text(SMALL)
    return p


@pytest.fixture
def endless(tmp_path: Path) -> Path:
    p = tmp_path / "endless.yaml"
    p.write_text(ENDLESS)
    return p


@pytest.fixture(scope="module")
def two_runs() -> tuple:
    sc = load_scenario("paper-no-obstacles")
    return run(sc, seed=0, log_every=10), run(sc, seed=1, log_every=10, controller="apf")


# --------------------------------------------------------------------------- refuse, replace


def test_a_run_folder_is_not_replaced_without_overwrite(small: Path, tmp_path: Path, capsys):
    out = tmp_path / "run"
    assert main(["run", str(small), "--out", str(out), "-q"]) == 0
    before = snapshot(out)
    assert {"paths.png", "wheels.png", *RUN_FILES} <= set(before)
    assert main(["run", str(small), "--out", str(out), "--no-figures", "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(out) in err[0] and "--overwrite" in err[0], err
    assert snapshot(out) == before
    # With --overwrite the folder is replaced as a whole: the old figures are gone.
    assert main(["run", str(small), "--out", str(out), "--no-figures", "--seed", "5", "-q"]) == 2
    assert main(["run", str(small), "--out", str(out), "--no-figures", "--seed", "5",
                 "--overwrite", "-q"]) == 0  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == sorted(RUN_FILES)
    assert load_run(out).seed == 5
    assert json.loads((out / "metrics.json").read_text())["seed"] == 5
    assert leftovers(out) == []


def test_an_empty_folder_is_filled_and_keeps_its_permissions(small: Path, tmp_path: Path):
    out = tmp_path / "empty"
    out.mkdir(mode=0o750)
    os.chmod(out, 0o750)
    assert main(["run", str(small), "--out", str(out), "--no-figures", "-q"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(RUN_FILES)
    assert out.stat().st_mode & 0o777 == 0o750
    assert leftovers(out) == []


def test_overwrite_refuses_a_folder_that_is_not_a_run(small: Path, tmp_path: Path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    rc = main(["run", str(small), "--out", str(out), "--overwrite", "-q"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "not a run folder" in err and len(err.strip().splitlines()) == 1
    assert [p.name for p in out.iterdir()] == ["notes.txt"]
    assert leftovers(out) == []


def test_an_exception_between_the_writes_leaves_the_old_folder(two_runs, tmp_path: Path):
    old, new = two_runs
    out = tmp_path / "run"
    save_run(old, out)
    before = snapshot(out)

    class Interrupted(Exception):
        pass

    for k in range(1, len(RUN_FILES) + 1):  # after the k-th file written (5: all of them)

        def stop(done: float, total: float, k: int = k) -> None:
            if done == k:
                raise Interrupted

        with pytest.raises(Interrupted), run_folder(out, overwrite=True) as folder:
            write_run(new, folder, progress=stop)
        assert snapshot(out) == before, k
        assert leftovers(out) == [], k
    save_run(new, out, overwrite=True)
    assert load_run(out).seed == 1 and load_run(out).controller == "apf"
    assert leftovers(out) == []


def _kill_when(proc: subprocess.Popen, ready: Callable[[], bool]) -> bool:
    """Poll until ``ready()`` (then SIGKILL ``proc``: True) or until ``proc`` ends (False)."""
    while proc.poll() is None:
        if ready():
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return True
        time.sleep(0.001)
    return False


@pytest.mark.parametrize(
    "point",
    ["staged", "scenario.yaml", "log.parquet", "metrics.json", "paths.png", "wheels.png"],
)
def test_sigkill_at_any_point_leaves_one_complete_run(small: Path, tmp_path: Path, point: str):
    out = tmp_path / "run"
    assert main(["run", str(small), "--out", str(out), "--seed", "1", "-q"]) == 0
    before = snapshot(out)
    proc = subprocess.Popen(
        [sys.executable, "-m", "fuzzynav.cli", "run", str(small), "--out", str(out),
         "--seed", "2", "--overwrite", "-q"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip

    def ready() -> bool:
        stages = [p for p in leftovers(out) if p.is_dir()]
        return bool(stages) and (point == "staged" or (stages[0] / point).exists())

    try:
        killed = _kill_when(proc, ready)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    # Figures take seconds after the run files: a kill there cannot miss.
    assert killed or point in ("paths.png", "wheels.png")
    # Either the old complete folder, byte for byte, or the new complete one.
    back = load_run(out)  # refuses files of two runs
    if back.seed == 1:
        assert snapshot(out) == before
    else:
        assert back.seed == 2 and not killed
    assert {"paths.png", "wheels.png", *RUN_FILES} <= {p.name for p in out.iterdir()}
    if killed:
        assert leftovers(out), "the kill should have left its staging folder"
    # The next run into the folder removes what the kill left behind.
    assert main(["run", str(small), "--out", str(out), "--seed", "3", "--overwrite",
                 "--no-figures", "-q"]) == 0  # fmt: skip
    assert leftovers(out) == [] and load_run(out).seed == 3


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_the_next_run_cleans_up_after_a_killed_one(two_runs, tmp_path: Path):
    old, new = two_runs
    out = tmp_path / "run"
    save_run(old, out)
    dead, alive = _dead_pid(), os.getppid()
    stale = tmp_path / f".run.{dead}.abc123.tmp"  # e.g. killed while writing
    stale.mkdir()
    (stale / "log.parquet").write_bytes(b"half a parq")
    busy = tmp_path / f".run.{alive}.def456.tmp"  # a run still going: left alone
    busy.mkdir()
    other = tmp_path / f".runs.{dead}.x.tmp"  # another folder's staging: left alone
    other.mkdir()
    save_run(new, out, overwrite=True)
    assert not stale.exists() and busy.is_dir() and other.is_dir()
    # Killed between the two renames of the fallback swap: the old folder is put back.
    shutil.rmtree(busy)
    moved = tmp_path / f".run.{dead}.abc123.old.tmp"
    out.rename(moved)
    with pytest.raises(InputError, match="not empty"), run_folder(out):
        pass
    assert not moved.exists() and load_run(out).seed == new.seed


# --------------------------------------------------------------------------- one run per folder


def test_load_run_refuses_files_of_two_runs(two_runs, tmp_path: Path):
    old, new = two_runs
    a, b = tmp_path / "a", tmp_path / "b"
    save_run(old, a)
    save_run(new, b)
    for name in RUN_FILES:
        mixed = tmp_path / f"mixed-{name}"
        shutil.copytree(a, mixed)
        shutil.copy(b / name, mixed / name)
        with pytest.raises(InputError, match="files of different runs") as err:
            load_run(mixed)
        assert name in str(err.value) and "\n" not in str(err.value)
    # A file from before run ids (no id at all) beside marked ones is refused too.
    mixed = tmp_path / "unmarked"
    shutil.copytree(a, mixed)
    metrics = json.loads((mixed / "metrics.json").read_text())
    del metrics["run_id"]
    (mixed / "metrics.json").write_text(json.dumps(metrics))
    with pytest.raises(InputError, match="unmarked run"):
        load_run(mixed)
    # The commands that read a run folder say so in one line.
    shutil.copy(b / "metrics.json", a / "metrics.json")
    for cmd in ("plot", "replay", "frames"):
        line = one_line(fuzzynav(cmd, str(a)))
        assert "files of different runs" in line and str(a) in line


def test_the_controller_is_recorded(small: Path, tmp_path: Path):
    out = tmp_path / "apf"
    res = fuzzynav("run", str(small), "--controller", "apf", "--out", str(out))
    assert res.returncode in (0, 1), res.stderr
    assert "controller apf" in res.stdout
    assert json.loads((out / "metrics.json").read_text())["controller"] == "apf"
    assert "controller apf" in (out / "config.yaml").read_text().splitlines()[0]
    assert "controller apf" in (out / "scenario.yaml").read_text().splitlines()[0]
    assert load_run(out).controller == "apf"
    res = fuzzynav("plot", str(out))
    assert res.returncode == 0 and "controller apf" in res.stdout
    fuzzy = tmp_path / "fuzzy"
    assert main(["run", str(small), "--out", str(fuzzy), "--no-figures", "-q"]) == 0
    assert json.loads((fuzzy / "metrics.json").read_text())["controller"] == "fuzzy"
    assert load_run(fuzzy).controller == "fuzzy"


# --------------------------------------------------------------------------- where it cannot write


def test_an_unwritable_out_is_refused_before_simulating(endless: Path, tmp_path: Path):
    out = endless / "run"  # its parent is a file
    line = one_line(fuzzynav("run", str(endless), "--out", str(out), timeout=300))
    assert str(endless) in line
    assert not out.exists()


def test_a_full_run_folder_is_refused_before_simulating(endless: Path, small: Path, tmp_path):
    out = tmp_path / "run"
    assert main(["run", str(small), "--out", str(out), "--no-figures", "-q"]) == 0
    before = snapshot(out)
    line = one_line(fuzzynav("run", str(endless), "--out", str(out), timeout=300))
    assert "--overwrite" in line
    assert snapshot(out) == before


@pytest.fixture
def mount(tmp_path: Path):
    """``mount(options) -> DIR``: a tmpfs on a fresh folder, unmounted afterwards."""
    mounted: list[Path] = []

    def make(options: str) -> Path:
        where = tmp_path / f"mnt{len(mounted)}"
        where.mkdir()
        res = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True
        )
        if res.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {res.stderr.decode().strip()}")
        mounted.append(where)
        return where

    yield make
    for where in mounted:
        subprocess.run(["umount", str(where)], check=False)


def test_a_read_only_place_is_refused_before_simulating(endless: Path, mount):
    ro = mount("size=64k,ro")
    line = one_line(fuzzynav("run", str(endless), "--out", str(ro / "run"), timeout=300))
    assert str(ro / "run") in line and "Read-only file system" in line


def test_a_full_disk_names_the_file_and_keeps_the_old_run(small: Path, mount):
    disk = mount("size=200k")
    out = disk / "run"
    assert main(["run", str(small), "--out", str(out), "--no-figures", "-q"]) == 0
    before = snapshot(out)
    used = sum(len(v) for v in before.values())
    assert used < 100_000, used  # the small run fits; paper-dynamic's log does not
    res = fuzzynav("run", "paper-dynamic", "--out", str(out), "--overwrite", "--no-figures")
    line = one_line(res)
    assert "No space left on device" in line
    assert f"{out}/" in line  # names the file: e.g. .../run/log.parquet
    assert snapshot(out) == before
    assert leftovers(out) == []
