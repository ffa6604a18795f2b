"""Optional dependencies: which extra installs what, and the error when one is missing.

The core install (``pip install fuzzynav``) simulates, logs, plots and benchmarks. A few
features need more, installed as extras (``pip install 'fuzzynav[EXTRA]'``):

==========  ==================  ==================================================
extra       installs            needed by
==========  ==================  ==================================================
``orca``    ``pyrvo``           the ``orca`` and ``orca-oracle`` controllers
``mp4``     ``imageio-ffmpeg``  ``fuzzynav animate -o run.mp4`` (GIF needs nothing)
``report``  ``scipy``           ``fuzzynav report`` (Wilson and bootstrap intervals)
``dask``    ``distributed``     ``fuzzynav bench --scheduler tcp://HOST:8786``
``tune``    ``cma``, ``scipy``  ``fuzzynav tune`` (CMA-ES; the held-out intervals)
``irsim``   ``ir-sim``          :func:`fuzzynav.bridges.irsim.register` (IR-SIM behaviours)
``rl``      ``gymnasium``,      :mod:`fuzzynav.envs` (Gymnasium and PettingZoo
            ``pettingzoo``      environments)
``all``     all of the above
==========  ==================  ==================================================

Each is imported where it is used, through :func:`require`, so that a missing one
fails with one line naming the extra, not with a traceback at import time.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from fuzzynav.errors import InputError

__all__ = ["EXTRAS", "MissingExtraError", "require"]

#: The distribution that each extra installs, by the module imported from it.
EXTRAS: dict[str, tuple[str, str]] = {
    "pyrvo": ("orca", "pyrvo"),
    "imageio_ffmpeg": ("mp4", "imageio-ffmpeg"),
    "scipy": ("report", "scipy"),
    "distributed": ("dask", "dask[distributed]"),
    "cma": ("tune", "cma"),
    "irsim": ("irsim", "ir-sim"),
    "gymnasium": ("rl", "gymnasium"),
    "pettingzoo": ("rl", "pettingzoo"),
}


class MissingExtraError(InputError, ImportError):
    """A feature needs an optional dependency that is not installed.

    An :class:`~fuzzynav.errors.InputError` (the CLI prints its one line and exits with
    status 2) and an :class:`ImportError` (what Python code would expect).

    Parameters
    ----------
    feature
        What needs it, e.g. ``"controller 'orca'"``.
    module
        The top-level module that could not be imported, e.g. ``"pyrvo"``.

    Examples
    --------
    >>> print(MissingExtraError("controller 'orca'", "pyrvo"))
    controller 'orca': needs pyrvo, which is not installed; pip install 'fuzzynav[orca]'
    """

    def __init__(self, feature: str, module: str) -> None:
        extra, dist = EXTRAS.get(module, ("all", module))
        self.feature = feature
        self.module = module
        self.extra = extra
        super().__init__(
            None,
            feature,
            f"needs {dist}, which is not installed; pip install 'fuzzynav[{extra}]'",
        )
        self.name = module

    def __reduce__(self) -> tuple[object, ...]:
        return (type(self), (self.feature, self.module))


def require(module: str, feature: str) -> ModuleType:
    """Import ``module`` (an optional dependency), or raise :class:`MissingExtraError`.

    Parameters
    ----------
    module
        Dotted module name; its top-level package must be a key of :data:`EXTRAS`.
    feature
        What needs it, for the message (``"fuzzynav report"``, ``"MP4 animations"``).

    Returns
    -------
    ModuleType
        The imported module.
    """
    top = module.partition(".")[0]
    try:
        return importlib.import_module(module)
    except ImportError as err:
        if err.name is not None and err.name.partition(".")[0] != top:
            raise  # the dependency is there but one of its own imports is broken
        raise MissingExtraError(feature, top) from err
