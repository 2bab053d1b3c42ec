"""Type hints of the mdlc package (docs/embedding.md)."""

import os
from typing import Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Source = Union[str, bytes, "os.PathLike[str]"]
"""A path (``str`` without a newline or ``<``, or ``os.PathLike``), the text itself (other
``str``), or the file's contents (``bytes``)."""

Floats = Union[npt.NDArray[np.float64], Sequence[float]]

class MdlcError(Exception):
    """Base class of mdlc's errors."""

class CompileError(MdlcError):
    """A behavior with errors."""

    diagnostics: List["Diagnostic"]
    """Every diagnostic of the file, warnings too."""

class LoadError(MdlcError):
    """Not a valid .mdlb file, or not for this robot."""

class RobotError(MdlcError):
    """A robot that is neither built in nor a readable robot file."""

class Diagnostic:
    """One diagnostic, as ``mdlc check --format json`` prints it."""

    code: str
    """``mdl::<stage>::<name>``; ``mdlc explain CODE`` prints its entry."""
    severity: Literal["error", "warning"]
    message: str
    file: str
    line: int
    """1-based."""
    column: int
    """1-based, in characters."""
    start: int
    """Byte offset of the primary label."""
    end: int
    """Byte offset after it."""
    help: Optional[str]

class Behavior:
    """A checked, compiled and verified behavior, for one robot."""

    @property
    def robot(self) -> str: ...
    @property
    def joints(self) -> List[str]:
        """The joints by id: the order of the engine's arrays."""
    @property
    def sensors(self) -> List[str]:
        """The sensors, in the order the engine takes their values."""
    @property
    def params(self) -> Dict[str, float]:
        """The parameters and the values compiled in."""
    @property
    def perceptors(self) -> List[str]:
        """Each joint's perceptor on the servers (``hj1``, ...), by joint id."""
    @property
    def effectors(self) -> List[str]:
        """Each joint's effector on the servers (``he1``, ...), by joint id."""
    @property
    def limits(self) -> List[Tuple[float, float, float]]:
        """Each joint's range and maximum speed, by joint id: (min deg, max deg, max deg/s)."""
    def to_bytes(self, strip: bool = False) -> bytes:
        """The .mdlb file (``strip``: without its source table)."""

def check(
    source: Source, *, robot: Optional[str] = None, params: Optional[Dict[str, float]] = None, name: Optional[str] = None
) -> List[Diagnostic]:
    """Every diagnostic of a behavior, as ``mdlc check --format json`` gives them.

    ``robot`` is a built-in robot (``robots()``) or a robot file; None: the one the file names,
    else the NAO. ``params`` gives parameter values by name; ``name`` is the file name shown (a
    name ending in .xml is read as XML)."""

def compile(
    source: Source, *, robot: Optional[str] = None, params: Optional[Dict[str, float]] = None, name: Optional[str] = None
) -> Behavior:
    """Checks and compiles a behavior (a .mdlb file is loaded). Raises CompileError with the
    diagnostics when it has errors."""

def load(source: Union[str, bytes, "os.PathLike[str]"], *, robot: Optional[str] = None) -> Behavior:
    """Loads and verifies a .mdlb file (a path, or its bytes). Raises LoadError."""

def robots() -> List[str]:
    """The built-in robots."""

class Engine:
    """The engine of a run: ``prep``, then ``main``, then ``then``, as ``mdlc run`` runs them,
    ticked once per 20 ms server cycle. A tick allocates nothing; the arrays it gives are the
    engine's own, rewritten in place each tick (copy one to keep it)."""

    def __init__(
        self,
        main: Behavior,
        *,
        prep: Optional[Behavior] = None,
        then: Optional[Behavior] = None,
        repeat: Optional[int] = None,
        duration: Optional[float] = None,
        step_timeout: Optional[float] = None,
        start: Literal["measured", "target"] = "measured",
    ) -> None:
        """``repeat``: how many times the main behavior runs (None: once, a gait until
        stopped); ``duration``: stop after this many seconds; ``step_timeout``: seconds after
        which a step sequence ends unconverged; ``start``: where a phase starts each joint from,
        the measured angle (the thesis; SimSpark) or the last target (rcssservermj's position
        control)."""
    @property
    def joints(self) -> List[str]:
        """The joints by id: the order of ``angles`` and of every array the engine gives."""
    @property
    def sensors(self) -> List[str]:
        """The sensors, in the order ``tick`` takes their values."""
    def tick(
        self, time: float, angles: Floats, sensors: Optional[Floats] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """One cycle: the server time (s), every joint's measured angle (degrees, by joint id),
        the sensors' values (``sensors`` order; None: all 0). Returns (targets in degrees, PID
        velocity commands in degrees/s); ``active`` says which joints to command."""
    @property
    def targets(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Each target's analytic velocity, degrees/s."""
    @property
    def commands(self) -> npt.NDArray[np.float64]: ...
    @property
    def active(self) -> npt.NDArray[np.bool_]: ...
    @property
    def done(self) -> bool:
        """Every behavior ran; the engine holds the joints it commanded."""
    @property
    def finished(self) -> bool:
        """The running behavior finished at the last tick (a gait: its first cycle ended)."""
    @property
    def main_begun(self) -> bool: ...
    @property
    def phase(self) -> int: ...
    def restart(self) -> None:
        """Start again from the first behavior."""
