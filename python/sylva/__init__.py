"""sylva: LiDAR-inertial odometry, a traversability network, an OpenVDB map and a semantic grid for
robots under a forest canopy, from Python with NumPy arrays in and out.

    import sylva
    points, fields = sylva.read("scan.ply")          # N x 3 float32 + {"time", "intensity", ...}
    src = sylva.open("../shared/data/kitti00")        # any input the CLI reads
    odo = sylva.Odometry(sylva.Config(), source=src)
    for frame in src:
        pose = odo.register(frame).pose               # 4 x 4 base pose at scan end

The classes and functions are the C++ library's (include/sylva/...), bound with pybind11 in the
extension module sylva._sylva; this file adds sylva.read and the package metadata. Errors the
library raises are sylva.Error (a ValueError) or, for files, sylva.FileError (also an OSError), with
the one-line message the CLI prints. Long calls release the GIL.
"""

import numpy as _np

from . import _sylva
from ._sylva import (  # noqa: F401  (the public API)
    Classifier,
    Cloud,
    Config,
    DnnConfig,
    ElevationMapConfig,
    Error,
    FileError,
    Frame,
    FrameIterator,
    FusionConfig,
    GridConfig,
    MapConfig,
    MapWindowConfig,
    NetConfig,
    NoiseConfig,
    Odometry,
    OdometryConfig,
    Registration,
    RunnerConfig,
    SegmentationConfig,
    SemanticGrid,
    Source,
    TrainConfig,
    VdbMap,
    default_config_yaml,
    default_model_path,
    deskew,
    label_scores,
    open,
    pose_at,
    read_cloud,
    run,
    simulate,
)

__version__ = _sylva.__version__

__all__ = [
    "Classifier", "Cloud", "Config", "DnnConfig", "ElevationMapConfig", "Error", "FileError", "Frame",
    "FrameIterator", "FusionConfig", "GridConfig", "MapConfig", "MapWindowConfig", "NetConfig", "NoiseConfig", "Odometry",
    "OdometryConfig", "Registration", "RunnerConfig", "SegmentationConfig", "SemanticGrid", "Source",
    "TrainConfig", "VdbMap", "default_config_yaml", "default_model_path", "deskew", "label_scores", "open",
    "pose_at", "read", "read_cloud", "run", "simulate", "__version__",
]


def read(path, dtype=_np.float32):
    """Reads a PLY, PCD, LAS or KITTI .bin scan (io::read_cloud).

    Returns (points, fields): points N x 3 in `dtype`, fields a dict of per-point arrays (time
    float32 s after the scan stamp, intensity float32, ring uint16, label uint16, extra fields
    float64; only those the file has). The fields are views into the library's arrays (no copy; their
    .base is the sylva.Cloud). The library keeps coordinates as float64 (georeferenced LAS keeps its
    millimetres), so float32 points are a converted copy; dtype=numpy.float64 returns the library's
    array itself. Raises sylva.FileError (OSError) for a missing file, sylva.Error (ValueError) for a
    bad one.
    """
    cloud = read_cloud(str(path))
    points = cloud.points
    dt = _np.dtype(dtype)
    if dt != _np.float64:
        points = points.astype(dt)
    return points, cloud.fields
