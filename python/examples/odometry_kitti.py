"""LiDAR odometry on the six shipped KITTI scans (../shared/data/kitti00 beside the repository).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/odometry_kitti.py [KITTI_DIR]
"""

import pathlib
import sys

import numpy as np

import sylva

REPO = pathlib.Path(__file__).resolve().parents[2]
data = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else REPO.parent / "shared" / "data" / "kitti00"

src = sylva.open(str(data))
print(src, src.info["kind"], "period", src.info["period"], "s")
odo = sylva.Odometry(sylva.Config(), source=src)  # KITTI has no IMU: constant-velocity prediction
for frame in src:
    r = odo.register(frame)
    x, y, z = r.pose[:3, 3]
    d = r.diagnostics
    print(f"scan {frame.index}: {len(frame):6d} points  t = ({x:6.2f}, {y:6.2f}, {z:5.2f}) m  "
          f"iterations {d['iterations']:2d}  correspondences {d['correspondences']:5d}  threshold {d['threshold']:.3f} m")
steps = np.linalg.norm(np.diff(odo.poses[:, :3, 3], axis=0), axis=1)
print(f"{len(odo.poses)} poses, {steps.mean():.2f} m per scan; local map {odo.local_map_voxels} voxels")
