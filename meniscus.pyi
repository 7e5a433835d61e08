"""meniscus: SPH with surface tension from an RBF-reconstructed interface.

`reconstruct(points, spacing)` gives a particle set's interface (normals and curvature);
`Simulation` runs a case file one step at a time. Both give the numbers of the command line.
"""

from os import PathLike
from typing import Any, Literal, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

DIAGNOSTICS: list[str]
"""The columns of `diagnostics.csv`, the keys of `Simulation.step()`'s dict."""

Diagnostics = dict[str, Union[int, float]]

class Reconstruction:
    """The interface of a particle set: per-particle arrays indexed like the input points."""

    c_sph: npt.NDArray[np.float64]
    """SPH colour at every particle, shape (N,)."""
    c_rbf: npt.NDArray[np.float64]
    """The fitted colour at every particle, shape (N,)."""
    normal: npt.NDArray[np.float64]
    """Unit outward normal, shape (N, D) (zero outside the band)."""
    curvature: npt.NDArray[np.float64]
    """Total curvature (1/R on a circle, 2/R on a sphere), shape (N,) (zero outside the band)."""
    band: npt.NDArray[np.bool_]
    """Whether the particle is in the interface band, shape (N,)."""
    unresolved: npt.NDArray[np.bool_]
    """Particles whose curvature is not that of one interface alone, shape (N,)."""
    data_points: npt.NDArray[np.float64]
    """The fit's data points, shape (M, D)."""
    data_values: npt.NDArray[np.float64]
    """The colour the fit is given at its data points, shape (M,)."""
    interfaces: int
    """Number of interfaces fitted."""
    fit_info: dict[str, Any]
    """The fit's summary: the JSON of `meniscus reconstruct --fit-info`."""

def reconstruct(
    points: npt.ArrayLike,
    spacing: float,
    h_ratio: float = 1.0,
    solver: Literal["adaptive", "global", "local"] = "adaptive",
    at: Literal["interface", "particle"] = "interface",
    eta: Optional[float] = None,
    discrepancy: bool = False,
) -> Reconstruction:
    """Reconstructs the interface of a particle set, as `meniscus reconstruct` does.

    `points` has shape (N, 2) or (N, 3): at least 8 particles, finite, no two equal.
    Raises ValueError on bad points or options, or a set with no interface.
    """

class Simulation:
    """A case being run, one step at a time: `meniscus run` without files."""

    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Simulation:
        """A simulation of the case file at `path` (OSError if unreadable, ValueError if bad)."""
    @staticmethod
    def from_text(text: str, name: str = "case") -> Simulation:
        """A simulation of the case given as TOML text (ValueError if bad)."""
    def step(self) -> Diagnostics:
        """One time step; its diagnostics (RuntimeError if the step fails)."""
    def run(self, until: Optional[float] = None) -> int:
        """Steps to `until` (default: the case's end time); the number of steps."""
    @property
    def diagnostics(self) -> Optional[Diagnostics]:
        """The last step's diagnostics, None before the first step."""
    @property
    def time(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    @property
    def force_evaluations(self) -> int:
        """Evaluations of the surface force so far (fewer than the steps with `time.force_interval`)."""
    @property
    def dimension(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def end_time(self) -> float: ...
    def __len__(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Shape (N, D)."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Shape (N, D)."""
    @property
    def pressure(self) -> npt.NDArray[np.float64]:
        """Shape (N,)."""
    @property
    def density(self) -> npt.NDArray[np.float64]:
        """Summation density at the present positions, shape (N,)."""
    @property
    def curvature(self) -> npt.NDArray[np.float64]:
        """Shape (N,)."""
    @property
    def normal(self) -> npt.NDArray[np.float64]:
        """Shape (N, D)."""
    @property
    def free_surface(self) -> npt.NDArray[np.bool_]:
        """Shape (N,)."""
    @property
    def id(self) -> npt.NDArray[np.uint32]:
        """Permanent particle numbers, shape (N,)."""
