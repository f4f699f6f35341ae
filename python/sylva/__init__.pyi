# Type stubs of the sylva package: the extension module's API (_sylva.pyi) and sylva.read.
from typing import Dict, Tuple, Union
import os

import numpy as np
import numpy.typing as npt

from ._sylva import *  # noqa: F401,F403
from ._sylva import Error as Error, FileError as FileError, open as open

__version__: str

def read(path: Union[str, os.PathLike], dtype: npt.DTypeLike = np.float32) -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
    """(points N x 3 in dtype, fields dict of per-point views) of a PLY, PCD, LAS or KITTI .bin scan."""
    ...
