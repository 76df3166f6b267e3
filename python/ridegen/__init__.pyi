"""Type stubs of ridegen (the compiled module ridegen._ridegen, re-exported)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__all__ = ["Diagnostic", "Model", "ModelError", "load", "study"]

_Path = Union[str, "os.PathLike[str]"]
_Set = Mapping[str, Union[float, str]]
_Weighting = Mapping[str, Optional[str]]

class Diagnostic:
    """One problem; the fields of the command line's JSON error object."""

    @property
    def severity(self) -> str: ...
    @property
    def file(self) -> Optional[str]: ...
    @property
    def line(self) -> Optional[int]: ...
    @property
    def column(self) -> Optional[int]: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def message(self) -> str: ...
    @property
    def hint(self) -> Optional[str]: ...
    @property
    def notes(self) -> List[Tuple[int, int, str]]:
        """Other places in ``file`` the problem involves, as ``(line, column, message)``."""
        ...

class ModelError(ValueError):
    """A model or study file, or a value set for it, is invalid."""

    diagnostics: List[Diagnostic]

class Model:
    """A derived model at one parameter set (``ridegen.load``)."""

    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def warnings(self) -> List[Diagnostic]: ...
    @property
    def coordinates(self) -> List[str]: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def outputs(self) -> List[str]: ...
    @property
    def parameters(self) -> List[Tuple[str, float]]: ...
    @property
    def input_offsets_m(self) -> npt.NDArray[np.float64]: ...
    @property
    def input_lateral_m(self) -> npt.NDArray[np.float64]: ...
    def matrices(self) -> Dict[str, npt.NDArray[np.float64]]:
        """``{"M", "C", "K", "Kq", "Cq"}``."""
    def output_maps(self) -> Dict[str, npt.NDArray[np.float64]]:
        """``{"displacement", "velocity", "acceleration", "road", "road_rate"}``."""
    def modes(self) -> Dict[str, Any]:
        """The document ``ridegen modes --format json`` prints."""
    def static(self) -> Dict[str, Any]:
        """The document ``ridegen static --format json`` prints."""
    def card(self) -> str:
        """The review card ``ridegen card`` prints."""
    def response(
        self,
        road: str = "iso8608:B",
        speed_kmh: float = 60.0,
        band: Optional[Tuple[float, float]] = None,
        points: int = 2000,
        weighting: Optional[_Weighting] = None,
        coherence: Optional[str] = None,
        track_width: Optional[float] = None,
    ) -> Dict[str, Any]:
        """The document ``ridegen response --format json`` prints, plus the arrays
        ``frequencies_hz``, ``road_psd`` and each output's ``psd``."""
    def road_input(
        self,
        road: str = "iso8608:B",
        speed_kmh: float = 60.0,
        duration_s: float = 60.0,
        rate_hz: float = 1000.0,
        seed: int = 1,
        coherence: Optional[str] = None,
        track_width: Optional[float] = None,
    ) -> Dict[str, Any]:
        """``elevation`` and ``elevation_rate`` of shape ``(samples, inputs)``."""
    def frequency_response(
        self, f_hz: npt.ArrayLike
    ) -> npt.NDArray[np.complex128]:
        """Shape ``(len(f_hz), outputs, inputs)``."""
    def simulate(
        self,
        elevation: npt.ArrayLike,
        rate_hz: float,
        elevation_rate: Optional[npt.ArrayLike] = None,
        outputs: Optional[Sequence[str]] = None,
        weighting: Optional[_Weighting] = None,
    ) -> Dict[str, Any]: ...

def load(path: _Path, set: Optional[_Set] = None) -> Model: ...
def study(path: _Path) -> Dict[str, Any]:
    """The document ``ridegen study --format json`` prints (``files`` empty: nothing is written)."""
def diff(
    old: str,
    new: str,
    study: Optional[_Path] = None,
    fail_on: Optional[str] = None,
) -> Dict[str, Any]:
    """The document ``ridegen diff OLD NEW --format json`` prints."""
