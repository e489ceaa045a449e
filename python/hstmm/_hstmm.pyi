"""Type stubs of the compiled part of hstmm (`hstmm._hstmm`)."""

import os
from typing import Optional, Union

import numpy as np
import numpy.typing as npt

MEMORY_PREFIX: str

class HstmmError(Exception):
    """An error of hstmm: a file that cannot be read, an argument or value that cannot be used,
    or an output that cannot be written. The message says what and where."""

class Motion:
    """A motion: named 3-D points sampled at a fixed rate, in metres."""

    def __init__(
        self,
        positions: npt.ArrayLike,
        names: list[str],
        rate: float,
        name: str = "motion",
        up: str = "y",
    ) -> None:
        """From a float array of frames x points x 3 (metres; NaN marks a missing point), the
        point names and the rate in frames per second; `up` is "y" or "z"."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Positions in metres, frames x points x 3; NaN where a point is missing."""
    @property
    def present(self) -> npt.NDArray[np.bool_]:
        """Whether each point was seen in each frame, frames x points."""
    @property
    def names(self) -> list[str]:
        """The point names (BVH: every joint, then `<joint>_End` after a joint with an end site)."""
    @property
    def rate(self) -> float:
        """Frames per second."""
    @property
    def name(self) -> str:
        """The motion's name (a file's stem)."""
    @property
    def up(self) -> str:
        """The axis that points up: "y" or "z"."""
    @property
    def joints(self) -> Optional[list[str]]:
        """The BVH joints, parent first, when the motion came from BVH; else None."""
    def write(self, path: Union[str, os.PathLike[str]]) -> str:
        """Writes the motion in the format the extension names (.trc, .csv, .bvh, .gltf, .glb);
        returns the format's name."""
    def __len__(self) -> int: ...

def read(
    path: Union[str, os.PathLike[str]],
    *,
    units: Optional[str] = None,
    up: Optional[str] = None,
    columns: Optional[str] = None,
) -> Motion:
    """Reads a motion file (BVH, C3D, TRC, CSV, UNIPEN) with the project's readers."""

def run_command(
    args: list[str], inputs: list[Motion]
) -> tuple[list[str], list[str], list[tuple[str, Motion]]]:
    """Runs an `hstmm` command line in-process: the lines printed, the notes, the motions written."""
