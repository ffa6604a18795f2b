"""The seeded CMA-ES of ``fuzzynav tune`` (the ``cma`` package, the ``tune`` extra).

`Search` wraps ``cma.CMAEvolutionStrategy`` so that the same seed always
gives the same candidates: its normal draws come from a private
``numpy.random.Generator`` seeded from ``numpy.random.SeedSequence(seed)`` (cma's
``randn`` option; the global ``numpy.random`` state is neither used nor changed), and
cma prints and writes nothing. The search is sequential: generation ``g + 1``'s
candidates depend on the objective values of generation ``g`` (and on nothing else), so
replaying the stored values of the finished generations re-creates the search exactly,
which is how a rerun resumes (:mod:`fuzzynav.tune.runner`).

Termination: the budget (a number of candidate evaluations) decides; the criteria of
cma that would stop a search whose objective is flat or stagnant (``tolfun``,
``tolfunhist``, ``tolflatfitness``, ``tolstagnation``, ``tolx``) are turned off, since
outcome-based objectives are often flat for a few generations. The numerical criteria
(``tolconditioncov``, ``tolupsigma``) stay: when one fires, :meth:`Search.stop` says
which and the search ends before its budget.

No file I/O, no plotting.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav.extras import require

__all__ = ["Search", "default_popsize"]

FloatArray = NDArray[np.float64]

_NEVER = 10**12


def default_popsize(dim: int) -> int:
    """cma's default population size ``4 + floor(3 ln dim)``.

    Examples
    --------
    >>> default_popsize(2), default_popsize(40)
    (6, 15)
    """
    return 4 + int(3 * math.log(max(1, dim)))


class Search:
    """A seeded CMA-ES: :meth:`ask` a generation, :meth:`tell` its objective values.

    Parameters
    ----------
    x0 : (dim,) the starting mean
    sigma0 : the initial step size (coordinates' units)
    seed : fixes every random draw of the search
    popsize : candidates per generation; default :func:`default_popsize`
    """

    def __init__(
        self, x0: ArrayLike, sigma0: float, *, seed: int, popsize: int | None = None
    ) -> None:
        cma = require("cma", "fuzzynav tune")
        start = np.asarray(x0, dtype=np.float64).ravel()
        rng = np.random.default_rng(np.random.SeedSequence(int(seed)))

        def randn(*shape: int) -> FloatArray:
            return rng.standard_normal(shape)

        opts: dict[str, Any] = {
            "seed": math.nan,  # not cma's global seeding: the draws come from randn
            "randn": randn,
            "popsize": int(popsize) if popsize else default_popsize(start.size),
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
            "verb_filenameprefix": "",
            "tolfun": 0,
            "tolfunhist": 0,
            "tolflatfitness": _NEVER,
            "tolstagnation": _NEVER,
            "tolx": 0,
            "maxiter": math.inf,
            "maxfevals": math.inf,
        }
        self.dim = int(start.size)
        self.es = cma.CMAEvolutionStrategy(start.tolist(), float(sigma0), opts)
        self.popsize = int(self.es.popsize)
        self._asked: list[Any] = []

    def ask(self) -> list[FloatArray]:
        """The next generation's ``popsize`` candidates, each (dim,) float64."""
        self._asked = self.es.ask()
        return [np.asarray(x, dtype=np.float64) for x in self._asked]

    def tell(self, values: Sequence[float]) -> None:
        """The objective values of the candidates of the last :meth:`ask`, in its order."""
        if len(values) != len(self._asked):
            raise ValueError(f"expected {len(self._asked)} values, got {len(values)}")
        self.es.tell(self._asked, [float(v) for v in values])
        self._asked = []

    def stop(self) -> dict[str, Any]:
        """The termination criteria that fired (empty while the search goes on)."""
        return dict(self.es.stop())
