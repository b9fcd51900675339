"""Polycube Shape Space. The native solver lives in polycube._core and is re-exported here
(polycube.solve, polycube.Solution, polycube.PolycubeError, ...); polycube.batch meshes whole
datasets on Dask and is imported only when asked for (its dependencies are optional)."""

from ._core import *  # noqa: F401,F403  every public function and type of the core
from ._core import __version__  # noqa: F401
