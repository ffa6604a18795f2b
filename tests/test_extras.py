"""The core install works without the extras; a feature that needs one says which.

Each CLI call runs in a subprocess whose ``sys.meta_path`` starts with a finder that
refuses the optional dependencies (pyrvo, scipy, imageio, imageio-ffmpeg, Dask,
Playwright, IR-SIM), as if they were not installed.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from fuzzynav.extras import EXTRAS, MissingExtraError

ROOT = Path(__file__).resolve().parent.parent
BLOCKED = (
    "pyrvo", "scipy", "imageio", "imageio_ffmpeg", "dask", "distributed", "playwright", "irsim",
    "gymnasium", "pettingzoo", "cma",
)  # fmt: skip

BLOCKER = f"""
import sys

BLOCKED = {BLOCKED!r}
already = sorted(set(BLOCKED) & set(sys.modules))
assert not already, f"imported before the test could block them: {{already}}"


class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked)", name=name)
        return None


sys.meta_path.insert(0, Blocker())
"""

CLI = BLOCKER + "\nfrom fuzzynav.cli import main\nsys.exit(main(sys.argv[1:]))\n"


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", CLI, *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=1800,
    )


def _one_line_naming(res: subprocess.CompletedProcess[str], extra: str) -> str:
    assert res.returncode == 2, res.stdout + res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert f"pip install 'fuzzynav[{extra}]'" in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def core_run(tmp_path_factory):
    """``fuzzynav run paper-dynamic`` (the README's main job) without any extra."""
    tmp = tmp_path_factory.mktemp("core")
    res = _cli("run", "paper-dynamic", "--out", str(tmp / "run"), "--quiet", cwd=tmp)
    return tmp, res


def test_main_job_runs_without_the_extras(core_run):
    tmp, res = core_run
    assert res.returncode == 0, res.stdout + res.stderr  # 0: every robot arrived
    for name in ("log.parquet", "metrics.json", "paths.png"):
        assert (tmp / "run" / name).is_file(), name
    assert json.loads((tmp / "run" / "metrics.json").read_text())["success"] is True


@pytest.mark.parametrize("controller", ["orca", "orca-oracle"])
def test_orca_without_pyrvo_is_one_line_naming_the_extra(controller, tmp_path):
    res = _cli("run", "paper-dynamic", "--controller", controller, "--quiet", cwd=tmp_path)
    line = _one_line_naming(res, "orca")
    assert controller in line and "pyrvo" in line


def test_registry_lists_orca_without_pyrvo():
    code = BLOCKER + (
        "from fuzzynav.config import Config\n"
        "from fuzzynav.controllers import controller_names, make_controller\n"
        "from fuzzynav.extras import MissingExtraError\n"
        "assert {'orca', 'orca-oracle'} <= set(controller_names()), controller_names()\n"
        "make_controller('apf', Config())\n"
        "try:\n"
        "    make_controller('orca', Config())\n"
        "except ImportError as err:\n"
        "    assert isinstance(err, MissingExtraError) and err.extra == 'orca', err\n"
        "    print('refused:', err)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("refused: controller 'orca': needs pyrvo")


def test_mp4_without_imageio_ffmpeg_names_the_extra(core_run):
    tmp, res = core_run
    assert res.returncode == 0, res.stderr
    out = tmp / "run.mp4"
    res = _cli("animate", str(tmp / "run"), "-o", str(out), "--quiet", cwd=tmp)
    assert "MP4" in _one_line_naming(res, "mp4")
    assert not out.exists()
    assert not [p for p in tmp.iterdir() if p.name.startswith("run.mp4")]  # no temporary


def test_report_without_scipy_names_the_extra(results_db, tmp_path):
    res = _cli("report", str(results_db), cwd=tmp_path)
    assert "scipy" in _one_line_naming(res, "report")


def test_bench_on_a_cluster_without_dask_names_the_extra(tmp_path):
    res = _cli(
        "bench", "--suite", "smoke", "--planners", "fuzzy", "--seeds", "1",
        "--db", str(tmp_path / "r.sqlite"), "--scheduler", "tcp://127.0.0.1:1", "--quiet",
        cwd=tmp_path,
    )  # fmt: skip
    _one_line_naming(res, "dask")


def test_tune_without_cma_names_the_extra(tmp_path):
    res = _cli("tune", "--suite", "smoke", "--budget", "1", "--db", str(tmp_path / "t.sqlite"),
               cwd=tmp_path)  # fmt: skip
    assert "fuzzynav tune: needs cma" in _one_line_naming(res, "tune")
    assert not (tmp_path / "t.sqlite").exists()


def test_the_envs_without_gymnasium_name_the_rl_extra():
    code = BLOCKER + (
        "import fuzzynav, fuzzynav.simulate\n"
        "from fuzzynav.extras import MissingExtraError\n"
        "try:\n"
        "    import fuzzynav.envs\n"
        "except ImportError as err:\n"
        "    assert isinstance(err, MissingExtraError) and err.extra == 'rl', err\n"
        "    print('refused:', err)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == (
        "refused: fuzzynav.envs: needs gymnasium, which is not installed; "
        "pip install 'fuzzynav[rl]'"
    )


def test_every_extra_named_in_a_message_exists_and_all_holds_them():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = meta["optional-dependencies"]
    core = " ".join(meta["dependencies"]).lower()
    for module, (extra, dist) in EXTRAS.items():
        assert any(req.startswith(dist) for req in extras[extra]), (extra, dist)
        assert dist.partition("[")[0] not in core, f"{dist} is in the core dependencies"
        assert extra in extras["all"][0], extra
        assert module in BLOCKED
    assert "fuzzynav[all]" in extras["test"]


def test_missing_extra_error_is_an_input_error_and_an_import_error():
    import pickle

    from fuzzynav.errors import InputError

    err = MissingExtraError("controller 'orca'", "pyrvo")
    assert isinstance(err, InputError) and isinstance(err, ImportError)
    again = pickle.loads(pickle.dumps(err))  # crosses process boundaries in the bench
    assert str(again) == str(err) and again.extra == "orca"
