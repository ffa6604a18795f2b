"""The same bits on every x86-64 CPU (docs/reproducibility.md).

Three checks that would each fail if the simulation depended on the CPU it runs on:

1. the digest cases, rerun in subprocesses with the CPU features that numpy
   (``NPY_DISABLE_CPU_FEATURES``), numba (``NUMBA_CPU_NAME=generic``) and glibc's libm
   (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX``) dispatch on turned off, give the
   stored digests. (Before fuzzynav.fpmath, the glibc variant alone changed three of the
   six logs on an AVX2 machine: docs/reproducibility.md.)
2. no module on the simulation's path (world, sensing, controllers, kinematics, fuzzy
   inference, scenario generation) names a transcendental function of numpy or of
   ``math`` (numpy's are CPU-dispatched; ``math``'s, and numba's compiled ``math.sin``,
   are libm's): checked in their syntax trees;
3. a simulation, with noise, calls none of numpy's or Python's transcendental functions
   (numpy's are CPU-dispatched, Python's are libm's): they are replaced by functions that
   raise, and the run must still go through.
"""

from __future__ import annotations

import ast
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

STORE = Path(__file__).parent / "data" / "log_digests.json"


def _numpy_features(*groups: str) -> str:
    """The names numpy uses for the dispatch targets of the given kinds, for this numpy."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__ as targets
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__ as targets
    names = []
    for t in targets:
        if "avx512" in groups and (t.startswith("AVX512") or t == "X86_V4"):
            names.append(t)
        if "avx2" in groups and t in ("X86_V3", "AVX2", "FMA3", "AVX", "F16C", "FMA4"):
            names.append(t)
    return " ".join(names)


_GLIBC = platform.libc_ver()[0] == "glibc"
VARIANTS = {
    "numpy-without-avx512": {"NPY_DISABLE_CPU_FEATURES": _numpy_features("avx512")},
    "numpy-without-avx512-avx2-fma": {
        "NPY_DISABLE_CPU_FEATURES": _numpy_features("avx512", "avx2")
    },
    "numba-generic-cpu": {"NUMBA_CPU_NAME": "generic"},
    "glibc-without-fma-avx2-avx": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX"},
    "all-of-them": {
        "NPY_DISABLE_CPU_FEATURES": _numpy_features("avx512", "avx2"),
        "NUMBA_CPU_NAME": "generic",
        "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX",
    },
}


def _digests(env_extra: dict[str, str]) -> dict[str, str]:
    env = {**os.environ, **env_extra}
    proc = subprocess.run(
        [sys.executable, "-m", "fuzzynav.reproducibility"],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout)


@pytest.mark.slow
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_digests_do_not_depend_on_the_cpu_features_used(variant):
    if variant.startswith("glibc") and not _GLIBC:
        pytest.fail("this check needs glibc (GLIBC_TUNABLES); fuzzynav's CI runs on glibc")
    stored = json.loads(STORE.read_text())
    assert _digests(VARIANTS[variant]) == stored


def test_the_glibc_variant_really_changes_libm():
    """The GLIBC_TUNABLES variant is not a no-op: libm's sin then differs on some inputs."""
    code = (
        "import numpy as np, hashlib;"
        "x = np.random.default_rng(1).uniform(-7, 7, 200000);"
        "print(hashlib.sha256(np.sin(x).tobytes()).hexdigest())"
    )
    plain = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    masked = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={**os.environ, **VARIANTS["glibc-without-fma-avx2-avx"]},
    )
    assert plain.returncode == masked.returncode == 0
    cpuinfo = Path("/proc/cpuinfo")
    cpu = cpuinfo.read_text() if cpuinfo.exists() else ""
    if " fma " in cpu:  # with FMA, glibc picks its FMA build of sin, unless told not to
        assert plain.stdout != masked.stdout


_FORBIDDEN_NUMPY = (
    "sin cos tan arcsin arccos arctan arctan2 hypot exp exp2 expm1 log log2 log10 log1p "
    "power float_power sinh cosh tanh arcsinh arccosh arctanh cbrt sinc"
).split()
_FORBIDDEN_MATH = "sin cos tan asin acos atan atan2 hypot exp expm1 log log1p log2 log10 pow"
#: numpy.random.Generator methods whose transforms call libm (ziggurat tails, logs,
#: powers); ``random``, ``uniform``, ``integers``, ``choice`` and the shuffles are exact.
_FORBIDDEN_GENERATOR = (
    "standard_normal normal exponential standard_exponential gamma standard_gamma "
    "lognormal beta chisquare noncentral_chisquare f noncentral_f standard_t "
    "standard_cauchy vonmises wald weibull pareto power rayleigh laplace gumbel "
    "logistic logseries poisson binomial negative_binomial geometric zipf "
    "hypergeometric multivariate_normal multivariate_hypergeometric dirichlet "
    "triangular"
).split()


@pytest.mark.parametrize("config", ["default", "noisy", "noisy-fix"])
def test_a_run_calls_no_cpu_dependent_math(config, monkeypatch):
    from fuzzynav.io import load_config, load_scenario
    from fuzzynav.simulate import run

    scenario, cfg = load_scenario("paper-dynamic"), load_config(config)
    want = run(scenario, cfg, seed=2)  # before the functions are replaced

    def forbidden(name):
        def call(*args, **kwargs):
            raise AssertionError(f"the simulation called {name}")

        return call

    for name in _FORBIDDEN_NUMPY:
        monkeypatch.setattr(np, name, forbidden(f"numpy.{name}"))
    for name in _FORBIDDEN_MATH.split():
        monkeypatch.setattr(math, name, forbidden(f"math.{name}"))
    got = run(scenario, cfg, seed=2)
    assert got.pose.tobytes() == want.pose.tobytes()
    assert got.readings.tobytes() == want.readings.tobytes()


#: The modules whose arithmetic makes a run's log; display and statistics are not here.
_SIM_PATH = [
    "config.py",
    "scenario.py",
    "geometry.py",
    "spatial.py",
    "sensors.py",
    "kinematics.py",
    "motion.py",
    "crowd.py",
    "polygon_motion.py",
    "world.py",
    "simulate.py",
    "sim",
    "record.py",
    "families.py",
    "mapping.py",
    "localisation.py",
    "perception.py",
    "controllers",
    "fuzzy",
]


def test_no_simulation_module_names_a_cpu_dependent_function():
    src = Path(__file__).parents[1] / "src" / "fuzzynav"
    files = []
    for entry in _SIM_PATH:
        path = src / entry
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    numpy_names, math_names = set(_FORBIDDEN_NUMPY), set(_FORBIDDEN_MATH.split())
    generator_names = set(_FORBIDDEN_GENERATOR)
    found = []
    for file in files:
        for node in ast.walk(ast.parse(file.read_text())):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                owner, name = node.value.id, node.attr
                if (owner in ("np", "numpy") and name in numpy_names) or (
                    owner == "math" and name in math_names
                ):
                    found.append(f"{file.relative_to(src)}:{node.lineno}: {owner}.{name}")
            # a generator's method, called on any name but the portable module's
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Attribute)
                and node.func.attr in generator_names
                and not (isinstance(node.func.value, ast.Name) and node.func.value.id == "fm")
            ):
                found.append(f"{file.relative_to(src)}:{node.lineno}: .{node.func.attr}(...)")
    assert len(files) > 20
    assert not found, "use fuzzynav.fpmath instead:\n" + "\n".join(found)
