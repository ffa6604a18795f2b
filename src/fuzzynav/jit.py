"""Compiling the numba kernels before a run, in parallel, and saying so.

numba compiles a kernel the first time it is called with new argument types and keeps
the machine code in its disk cache (``cache=True``). The first run after an install
therefore compiles the kernels of a simulation (sensing, collision check, kinematics,
three scalar functions of :mod:`fuzzynav.fpmath`, and for the paper's navigator its
three kernels and the fuzzy inference):
about 32 s of CPU on the reference VM (2 AMD EPYC CPUs, numba 0.68), 15 s of it for the
fuzzy inference; a run with the cache filled loads them in well under a second. This
module knows which kernels a run calls and with which argument types
(:data:`KERNELS`), so that it can

- tell, without compiling anything, which of them are not in the cache yet
  (:func:`missing`; it reads numba's cache index files);
- compile those before the run, split over the CPUs (:func:`compile_kernels`: the other
  share is compiled by a ``python -m fuzzynav.jit`` subprocess writing to the same
  cache), which on 2 idle cores takes about half the time of compiling them one after
  the other;
- say so on stderr, only when something is compiled (:func:`prepare`, called by
  ``fuzzynav run``; ``--quiet`` silences it).

``fuzzynav compile`` (or ``python -m fuzzynav.jit``) compiles every kernel of
:data:`KERNELS` ahead of time and prints where the cache is.

Where the cache is: with ``NUMBA_CACHE_DIR`` set, there; otherwise in ``__pycache__``
beside each source file if that folder is writable (an editable install); otherwise
(a package installed in a read-only ``site-packages``) in numba's user-wide folder,
``$XDG_CACHE_HOME/numba`` or ``~/.cache/numba``, one per user. :func:`cache_dirs`
says which.

The argument types are those that :func:`fuzzynav.simulate.run` passes (a test runs a
simulation and checks that it compiles nothing else). What the kernels compute does not
depend on any of this: compiling them early, or in another process, gives the same
machine code.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, TextIO

if TYPE_CHECKING:
    from fuzzynav.config import Config

__all__ = [
    "KERNELS",
    "Kernel",
    "cache_dirs",
    "compile_kernels",
    "compile_missing",
    "kernels_for",
    "main",
    "missing",
    "prepare",
]


@dataclass(frozen=True)
class Kernel:
    """One compiled kernel and the argument types a run calls it with.

    Attributes
    ----------
    module, name : where the ``numba`` dispatcher is (``module.name``)
    args : the argument types, comma-separated: ``F1``/``F2``/``F3`` a C-contiguous
        float64 array of 1/2/3 dimensions, ``R`` before it read-only, ``A`` after it any
        layout; ``I1`` int64, ``B1`` bool, ``S1`` int8, ``H1`` int16 arrays; ``f8``, ``i8``
        scalars
    seconds : CPU seconds its compilation took on the reference VM (2 AMD EPYC CPUs,
        numba 0.68; ``benchmarks/cold_start.py --breakdown``), used to split the work
        and to announce how long it takes
    """

    module: str
    name: str
    args: str
    seconds: float

    def dispatcher(self) -> Any:
        """The numba dispatcher (imports its module)."""
        return getattr(importlib.import_module(self.module), self.name)

    def signature(self) -> tuple[Any, ...]:
        """The argument types as a tuple of numba types."""
        from numba import types

        scalars: dict[str, types.Type] = {
            "f8": types.float64,
            "i8": types.int64,
            "b1": types.boolean,
        }
        dtypes: dict[str, types.Type] = {
            "F": types.float64,
            "I": types.int64,
            "B": types.boolean,
            "S": types.int8,
            "H": types.int16,
        }
        out = []
        for code in (c.strip() for c in self.args.split(",")):
            if code in scalars:
                out.append(scalars[code])
                continue
            readonly = code.startswith("R")
            code = code.removeprefix("R")
            layout: Literal["A", "C"] = "A" if code.endswith("A") else "C"
            dtype, ndim = dtypes[code[0]], int(code[1:].removesuffix("A"))
            out.append(types.Array(dtype, ndim, layout, readonly=readonly))
        return tuple(out)


#: Every kernel a simulation calls from Python, by name, and the occupancy map's (for a
#: controller that maps; :func:`kernels_for` lists those of a run). (The functions they
#: call are compiled with them.) ``seconds``: see :class:`Kernel`.
KERNELS: dict[str, Kernel] = {
    k.name: k
    for k in (
        Kernel(
            "fuzzynav.spatial",
            "check_bodies",
            "F2, f8, F1, F2, F1, F2, F1, F2, F2, F2, B1, B1, f8",
            7.4,
        ),
        Kernel(
            "fuzzynav.spatial",
            "noiseless_readings",
            "F2, F1A, RF1, F1, I1, f8, f8, f8, f8, F2, F1, F2, F2",
            4.5,
        ),
        Kernel(
            "fuzzynav.spatial",
            "nearest_along_beams",
            "F2, F2, RF1, I1, f8, f8, f8, f8, F2, F1, F2, F2, f8",
            2.7,
        ),
        Kernel("fuzzynav.kinematics", "advance", "F2, F2, F2, F2, B1, F2, f8, f8, f8, f8, f8", 1.6),
        Kernel(
            "fuzzynav.controllers.paper",
            "_sense_kernel",
            "F2, F2, F1, F2, F2, F3, f8, f8, f8, f8, RF1, F1, F1, I1, F1, F3, F1, F1",
            0.9,
        ),
        Kernel(
            "fuzzynav.controllers.paper",
            "_decide_kernel",
            "F2, F2, B1, F1, F1, I1, F1, F1, F1, F1, F1, F1, I1, RF1, F2, F2, B1, B1, S1,"
            " F1, F1, F1, S1",
            1.8,
        ),
        Kernel(
            "fuzzynav.controllers.paper",
            "_finish_kernel",
            "F2, F2, F2, B1, F1, B1, I1, I1, F1, F2",
            0.5,
        ),
        Kernel("fuzzynav.fuzzy.fast", "infer_rows", "F2, RF1, RI1, B1, F2", 15.1),
        # perception (segments and tracks, for controllers that track bodies)
        Kernel(
            "fuzzynav.perception",
            "_update_kernel",
            "F2, F1, F1, F2, B1, f8, f8, F1, RF1, RI1, F3, F4, F2, I2, I2, I2, I2, I1, B2, B2,"
            " B2, I1, F3, F4, F2, F2, B2, I2, F2, F2, I2, I2, I2",
            22.4,
        ),
        Kernel(
            "fuzzynav.perception",
            "_segment_kernel",
            "F2, F1, F1, F2, B1, f8, F1, RF1, RI1, I1, F3, F4, F2, F2, B2, I2, F2, F2, I2",
            1.4,
        ),
        Kernel("fuzzynav.perception", "_moving_kernel", "F3, F4, B2, B2, B2, I2, f8, f8, B2", 0.6),
        # the occupancy map and planner (fuzzynav.mapping), for a controller that maps
        # (seconds: CPU time on the reference VM under load, fpmath's sincos included)
        Kernel(
            "fuzzynav.mapping",
            "_map_update_kernel",
            "S3, I2, F2, F1, F1, F2, f8, B2, B1, F1, F1, I1, I1, f8, f8, f8, i8, i8, i8, i8, f8,"
            " i8, i8, H3, I2, I1, S2",
            8.0,
        ),
        Kernel(
            "fuzzynav.mapping",
            "_plan_kernel",
            "H3, I2, I1, F2, F2, f8, f8, i8, F1, I1, I1, I1, I1, F1, F1, I1, I1, I1, I1, F2, I1,"
            " F1, I1",
            5.0,
        ),
        Kernel(
            "fuzzynav.mapping",
            "_path_free_kernel",
            "H3, I2, I1, F2, F2, f8, I1, B1",
            0.4,
        ),
        # portable math called from Python: the robots' initial headings
        # (RobotSpec.initial_heading_rad), the beams' half-angle (geometry)
        Kernel("fuzzynav.fpmath", "atan2", "f8, f8", 0.3),
        Kernel("fuzzynav.fpmath", "cos", "f8", 0.3),
        Kernel("fuzzynav.fpmath", "sin", "f8", 0.3),
        # and the Gaussian noise of sensors and encoders
        Kernel("fuzzynav.fpmath", "_box_muller", "F1, F1", 0.5),
        # the pose filter (fuzzynav.localisation), for controllers that use it
        Kernel("fuzzynav.localisation", "filter_step", "F2, F3, F2, F2, F2, f8, f8, f8", 2.0),
        # the pedestrians' social force (fuzzynav.crowd), for scenarios with pedestrians
        Kernel(
            "fuzzynav.crowd",
            "_integrate",
            "F2, F2, F2, B1, F1, F1, F1, B1, F2, F1, F2, F2, F1, F2, F2, f8, i8, f8, f8, f8, f8,"
            " f8, f8, f8, f8, f8",
            2.0,
        ),
    )
}


def kernels_for(
    controller: str = "fuzzy", noisy_sensors: bool = False, pedestrians: bool = False
) -> list[str]:
    """Names (keys of :data:`KERNELS`) of the kernels a run calls.

    Parameters
    ----------
    controller : the controller's registered name; only ``"fuzzy"`` (the paper's
        navigator) has kernels of its own
    noisy_sensors : sensor noise or dropout configured (``Config.sensors``): readings then
        come from ``nearest_along_beams`` instead of ``noiseless_readings``, with the
        noise of ``fpmath._box_muller``
    pedestrians : the scenario has pedestrians (``crowd._integrate``)
    """
    names = ["atan2", "cos", "sin", "check_bodies", "advance"]
    names += ["nearest_along_beams", "_box_muller"] if noisy_sensors else ["noiseless_readings"]
    if controller == "fuzzy":
        names += ["infer_rows", "_sense_kernel", "_decide_kernel", "_finish_kernel"]
    if pedestrians:
        names += ["_integrate"]
    return names


def _is_cached(kernel: Kernel) -> bool | None:
    """Whether numba's disk cache holds ``kernel`` for this machine (None: can't tell).

    Reads the kernel's cache index the way numba does before it compiles (numba's private
    ``Cache`` API; any change there gives None, never an exception).
    """
    try:
        disp = kernel.dispatcher()
        cache = disp._cache
        key = cache._index_key(kernel.signature(), disp.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # a numba internal changed: unknown, not an error
        return None


def missing(names: Iterable[str]) -> list[str]:
    """The kernels of ``names`` that would be compiled (not found in the cache).

    A kernel whose cache state cannot be read counts as missing.
    """
    return [n for n in names if _is_cached(KERNELS[n]) is not True]


def cache_dirs(names: Iterable[str] | None = None) -> list[str]:
    """The folders numba reads and writes the cache of these kernels in (default: all)."""
    dirs: list[str] = []
    for n in KERNELS if names is None else names:
        try:
            path = KERNELS[n].dispatcher()._cache.cache_path
        except Exception:  # numba internals, as in _is_cached
            continue
        if path not in dirs:
            dirs.append(path)
    return dirs


def _compile_here(names: Iterable[str]) -> None:
    for n in names:
        k = KERNELS[n]
        k.dispatcher().compile(k.signature())


def _split(names: Sequence[str], parts: int) -> list[list[str]]:
    """Longest first onto the least loaded part (the estimated seconds of each)."""
    shares: list[list[str]] = [[] for _ in range(parts)]
    load = [0.0] * parts
    for n in sorted(names, key=lambda n: -KERNELS[n].seconds):
        i = load.index(min(load))
        shares[i].append(n)
        load[i] += KERNELS[n].seconds
    return [s for s in shares if s]


def _workers() -> int:
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cpus = os.cpu_count() or 1
    env = os.environ.get("FUZZYNAV_JIT_WORKERS", "")
    return max(1, int(env)) if env.isdigit() else max(1, min(cpus, 4))


def compile_kernels(names: Sequence[str], workers: int | None = None) -> None:
    """Compile (or load from the cache) the kernels ``names``, in ``workers`` processes.

    This process compiles one share; each other share is compiled by a
    ``python -m fuzzynav.jit --worker`` subprocess, which writes it to the same cache.
    The kernels of those shares are then loaded from the cache on their first call here.
    If a subprocess fails, its kernels are simply compiled on first use, as without this
    module. ``workers`` defaults to the usable CPUs (at most 4), or the environment
    variable ``FUZZYNAV_JIT_WORKERS``.
    """
    shares = _split(list(names), workers or _workers())
    if not shares:
        return
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "fuzzynav.jit", "--worker", *share],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        for share in shares[1:]
    ]
    try:
        _compile_here(shares[0])
    finally:
        for p in procs:
            p.wait()


def compile_missing(
    names: Iterable[str], quiet: bool = False, file: TextIO | None = None
) -> list[str]:
    """Compile the kernels of ``names`` that are not cached, saying so first.

    Prints one line on ``file`` (default stderr) before compiling, unless ``quiet`` or
    nothing is to be compiled; then compiles with :func:`compile_kernels`.

    Returns
    -------
    list of str
        the kernels that were compiled (empty: all were in the cache)
    """
    todo = missing(names)
    if not todo:
        return []
    if not quiet:
        shares = _split(todo, _workers())
        estimate = max(sum(KERNELS[n].seconds for n in s) for s in shares)
        print(
            f"fuzzynav: compiling the numba kernels (first run only, ~{estimate:.0f} s)...",
            file=file or sys.stderr,
            flush=True,
        )
    compile_kernels(todo)
    return todo


def prepare(
    config: Config,
    controller: str = "fuzzy",
    quiet: bool = False,
    file: TextIO | None = None,
    *,
    pedestrians: bool = False,
) -> list[str]:
    """Before a run of ``controller`` on ``config`` (``pedestrians``: of a scenario with
    pedestrians): :func:`compile_missing` its kernels."""
    # noise or dropout: simulate.run reads the sensors with nearest_along_beams
    noisy = config.sensors.noise > 0 or config.sensors.dropout > 0
    return compile_missing(kernels_for(controller, noisy, pedestrians), quiet, file)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m fuzzynav.jit [--worker NAME ...] [--quiet]``: compile the kernels.

    Without ``--worker``: every kernel of :data:`KERNELS` that is not cached, in
    parallel; prints what it compiled, how long it took and where the cache is.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if args[:1] == ["--worker"]:
        _compile_here(args[1:])
        return 0
    quiet = "--quiet" in args or "-q" in args
    start = time.perf_counter()
    todo = compile_missing(KERNELS, quiet=quiet)
    if not quiet:
        took = time.perf_counter() - start
        done = f"compiled {len(todo)} kernel{'s' * (len(todo) != 1)} in {took:.1f} s"
        print(f"fuzzynav: {done if todo else 'all kernels were already compiled'}")
        for d in cache_dirs():
            print(f"  cache: {d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
