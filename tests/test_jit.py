"""fuzzynav.jit: the kernels a run compiles, the cache check, the message, the compile step.

Each test that needs an empty numba cache runs Python in a subprocess with a new
``NUMBA_CACHE_DIR`` (numba reads it once, at import).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from numba import typeof

from fuzzynav import jit

MESSAGE = "fuzzynav: compiling the numba kernels"


def python(code: str, cache: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop("FUZZYNAV_JIT_WORKERS", None)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, env=env
    )
    assert proc.returncode == 0, proc.stderr
    return proc


def test_signature_codes_are_the_types_numba_gives_arrays():
    ro = np.zeros(3)
    ro.setflags(write=False)
    examples = {
        "F1": np.zeros(3),
        "F2": np.zeros((3, 2)),
        "F3": np.zeros((3, 2, 2)),
        "RF1": ro,
        "F1A": np.zeros((3, 3))[:, 0],
        "I1": np.zeros(3, dtype=np.int64),
        "RI1": np.zeros(3, dtype=np.int64),
        "B1": np.zeros(3, dtype=bool),
        "S1": np.zeros(3, dtype=np.int8),
        "H3": np.zeros((3, 2, 2), dtype=np.int16),
        "f8": 1.5,
        "i8": 7,
    }
    examples["RI1"].setflags(write=False)
    k = jit.Kernel("m", "n", ", ".join(examples), 0.0)
    assert k.signature() == tuple(typeof(v) for v in examples.values())


def test_split_puts_every_kernel_in_exactly_one_share():
    names = list(jit.KERNELS)
    for parts in (1, 2, 3, 20):
        shares = jit._split(names, parts)
        assert 1 <= len(shares) <= parts
        assert sorted(n for s in shares for n in s) == sorted(names)
    loads = [sum(jit.KERNELS[n].seconds for n in s) for s in jit._split(names, 2)]
    assert max(loads) < sum(loads)  # the work is really shared


RUN_AND_LIST = """
    import json, sys
    from numba.core.dispatcher import Dispatcher
    from fuzzynav import jit
    from fuzzynav.io import load_config, load_scenario
    from fuzzynav.simulate import run

    config, controller = load_config({config!r}), {controller!r}
    before = jit.missing(jit.KERNELS)
    run(load_scenario("paper-dynamic"), config, seed=0, controller=controller)
    compiled = sorted(
        (name, str(sig))
        for mod in list(sys.modules.values())
        if getattr(mod, "__name__", "").startswith("fuzzynav")
        for name, d in vars(mod).items()
        if isinstance(d, Dispatcher) and d.py_func.__module__ == mod.__name__
        for sig in d.signatures
    )
    print(json.dumps([before, compiled]))
"""


@pytest.mark.parametrize(
    ("config", "controller", "noisy"),
    [("default", "fuzzy", False), ("noisy", "fuzzy", True), ("default", "goal", False)],
)
def test_a_run_calls_exactly_the_listed_kernels_with_the_listed_types(config, controller, noisy):
    # Fill the cache (a no-op when it is already filled), then run in a new process: there
    # every kernel is loaded from the cache, so the dispatchers with a signature are
    # exactly the kernels the run called from Python. A kernel missing from KERNELS, or
    # called with other types, would show up here (and be compiled by the run itself).
    python("from fuzzynav import jit; jit.main(['--quiet'])")
    out = python(RUN_AND_LIST.format(config=config, controller=controller)).stdout
    before, compiled = json.loads(out.splitlines()[-1])
    assert before == []
    expected = sorted(
        (n, str(jit.KERNELS[n].signature())) for n in jit.kernels_for(controller, noisy)
    )
    assert [tuple(c) for c in compiled] == expected


def test_a_run_with_pedestrians_calls_the_listed_kernels_too():
    python("from fuzzynav import jit; jit.main(['--quiet'])")
    crowd = RUN_AND_LIST.replace(
        'run(load_scenario("paper-dynamic"), config',
        "from fuzzynav.families import generate\n"
        "    sc = generate('crowd', 0, n=2, k=4).model_copy(update=dict(time_limit=3.0))\n"
        "    run(sc, config",
    )
    assert crowd != RUN_AND_LIST
    out = python(crowd.format(config="default", controller="fuzzy")).stdout
    before, compiled = json.loads(out.splitlines()[-1])
    assert before == []
    names = jit.kernels_for("fuzzy", False, pedestrians=True)
    assert "_integrate" in names
    expected = sorted((n, str(jit.KERNELS[n].signature())) for n in names)
    assert [tuple(c) for c in compiled] == expected


def test_prepare_names_the_kernels_of_the_run():
    from fuzzynav.io import load_config

    # all cached (the test above filled the cache, or fills it now): nothing to compile
    python("from fuzzynav import jit; jit.main(['--quiet'])")
    assert jit.prepare(load_config("noisy"), "fuzzy") == []
    assert jit.missing(jit.kernels_for("fuzzy", True)) == []


def test_compile_missing_says_so_once_and_fills_the_cache(tmp_path):
    # _finish_kernel and advance are the two cheapest kernels; two workers, so one of
    # them is compiled by the `python -m fuzzynav.jit --worker` subprocess.
    code = """
        import io, json
        from fuzzynav import jit
        names = ["_finish_kernel", "advance"]
        before = jit.missing(names)
        quiet_buf, loud_buf = io.StringIO(), io.StringIO()
        jit._workers = lambda: 2
        done = jit.compile_missing(names, quiet={quiet}, file=loud_buf)
        again = jit.compile_missing(names, file=loud_buf)
        print(json.dumps([before, done, again, loud_buf.getvalue(), jit.cache_dirs(names)]))
    """
    quiet = python(code.format(quiet=True), tmp_path / "q")
    before, done, again, text, dirs = json.loads(quiet.stdout.splitlines()[-1])
    assert before == ["_finish_kernel", "advance"]
    assert sorted(done) == ["_finish_kernel", "advance"] and again == []
    assert text == "" and quiet.stderr == ""
    assert all(Path(d).is_relative_to(tmp_path / "q") for d in dirs)

    loud = python(code.format(quiet=False), tmp_path / "l")
    before, done, again, text, _ = json.loads(loud.stdout.splitlines()[-1])
    assert len(done) == 2 and again == []
    assert text.count(MESSAGE) == 1 and text.endswith("\n")

    # a new process: numba itself loads both from the cache (its own statistics)
    check = """
        import json
        from fuzzynav import jit
        names = ["_finish_kernel", "advance"]
        missing, hits = jit.missing(names), []
        for k in (jit.KERNELS[n] for n in names):
            k.dispatcher().compile(k.signature())
            hits.append(sum(k.dispatcher().stats.cache_hits.values()))
        print(json.dumps([missing, hits]))
    """
    for cache in ("q", "l"):
        missing, hits = json.loads(python(check, tmp_path / cache).stdout.splitlines()[-1])
        assert missing == [] and hits == [1, 1]


def fuzzynav_cli(cache: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    env.pop("FUZZYNAV_JIT_WORKERS", None)
    return subprocess.run(
        [sys.executable, "-m", "fuzzynav.cli", *args], capture_output=True, text=True, env=env
    )


@pytest.mark.slow
def test_cli_says_it_compiles_only_when_it_does(tmp_path):
    """Two cold compiles (the `goal` controller's three kernels, then all of `fuzzy`)."""
    # --quiet: silent, and compiles all the same
    quiet = fuzzynav_cli(
        tmp_path / "a",
        "run",
        "paper-dynamic",
        "-o",
        str(tmp_path / "q"),
        "--controller",
        "goal",
        "--no-figures",
        "--quiet",
    )
    assert quiet.returncode in (0, 1) and quiet.stderr == "" and quiet.stdout == ""
    check = "from fuzzynav import jit; print(jit.missing(jit.kernels_for('goal')))"
    assert python(check, tmp_path / "a").stdout.strip() == "[]"
    cold = fuzzynav_cli(tmp_path / "b", "run", "paper-dynamic", "-o", str(tmp_path / "c"))
    assert cold.returncode == 0, cold.stderr
    assert cold.stderr.count(MESSAGE) == 1
    warm = fuzzynav_cli(tmp_path / "b", "run", "paper-dynamic", "-o", str(tmp_path / "w"))
    assert warm.returncode == 0 and MESSAGE not in warm.stderr + warm.stdout
    table = [line for line in cold.stdout.splitlines() if str(tmp_path) not in line]
    assert len(table) > 5
    assert table == [line for line in warm.stdout.splitlines() if str(tmp_path) not in line]
    # the compile step: only the kernels the default run did not need (noisy sensing,
    # the pose filter, the tracker, the occupancy map)
    left = len(set(jit.KERNELS) - set(jit.kernels_for("fuzzy")))
    assert left >= 3
    step = fuzzynav_cli(tmp_path / "b", "compile")
    assert step.returncode == 0, step.stderr
    assert f"compiled {left} kernels in" in step.stdout and str(tmp_path / "b") in step.stdout
    again = fuzzynav_cli(tmp_path / "b", "compile")
    assert "already compiled" in again.stdout and MESSAGE not in again.stderr


def test_bad_controller_file_is_one_line_before_any_compiling(tmp_path):
    # The controller is built before the kernels are compiled: a cold cache does not add
    # the compiling message (nor a long wait) in front of the one error line.
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("navigator:\n  oa_flc: no/such/oa.yaml\n")
    res = fuzzynav_cli(
        tmp_path / "cache",
        "run",
        "paper-dynamic",
        "--config",
        str(cfg),
        "-o",
        str(tmp_path / "run"),
    )
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "no/such/oa.yaml" in lines[0], res.stderr
    assert "navigator.oa_flc" in lines[0] and MESSAGE not in res.stderr
    heavy = ["infer_rows", "check_bodies", "noiseless_readings", "_decide_kernel"]
    check = f"from fuzzynav import jit; print(jit.missing({heavy!r}) == {heavy!r})"
    assert python(check, tmp_path / "cache").stdout.strip() == "True"
