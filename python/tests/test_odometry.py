"""sylva.Odometry against `sylva odometry`: the same trajectory and diagnostics; two objects on two
Python threads (the GIL is released while a scan registers)."""

import csv
import threading
import time

import numpy as np
import pytest

import sylva


def tum(path):
    rows = np.loadtxt(path, ndmin=2)
    return rows[:, 0], rows[:, 1:4], rows[:, 4:8]


def quat_to_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def python_trajectory(path, config=None, frames=0):
    src = sylva.open(str(path))
    odo = sylva.Odometry(config or sylva.Config(), source=src)
    results = [odo.register(f) for f in src.frames(frames)]
    return odo, results


def assert_same_trajectory(tum_path, odo, results):
    stamps, xyz, quat = tum(tum_path)
    poses = odo.poses
    assert len(stamps) == len(results) == len(poses)
    np.testing.assert_allclose(stamps, [r.time for r in results], atol=1e-9)
    np.testing.assert_allclose(poses[:, :3, 3], xyz, atol=2e-6)
    for R, q in zip(poses[:, :3, :3], quat):
        np.testing.assert_allclose(R, quat_to_matrix(q), atol=2e-6)
    np.testing.assert_allclose(np.asarray(results[-1]), poses[-1])


def test_trajectory_matches_cli_on_40_frames(cli, sequence, tmp_path):
    report = cli.report("odometry", sequence, "--out", tmp_path)
    assert report["frames"] == 40
    odo, results = python_trajectory(sequence)
    assert_same_trajectory(tmp_path / "trajectory.tum", odo, results)
    # frames.csv: the diagnostics the CLI reports, frame for frame.
    rows = list(csv.DictReader(open(tmp_path / "frames.csv")))
    assert len(rows) == 40
    for row, r in zip(rows, results):
        d = r.diagnostics
        assert int(row["iterations"]) == d["iterations"] == r.iterations
        assert int(row["correspondences"]) == d["correspondences"]
        assert int(row["keypoints"]) == d["keypoints"]
        assert float(row["threshold_m"]) == pytest.approx(d["threshold"], rel=1e-5, abs=1e-6)
        assert int(row["imu_used"]) == int(d["imu_used"]) and int(row["gravity_term"]) == int(d["gravity_term"])
        assert int(row["degenerate"]) == int(d["degenerate"]) == int(r.degenerate)
        assert float(row["translation_ratio"]) == pytest.approx(d["translation_ratio"], abs=1e-5)
        assert r.covariance.shape == (6, 6)
    assert report["icp"]["local_map_voxels"] == odo.local_map_voxels


def test_lidar_only_matches_cli_no_imu(cli, sequence, tmp_path):
    cli("odometry", sequence, "--out", tmp_path, "--no-imu", "--frames", 15)
    src = sylva.open(str(sequence))
    lidar_only = sylva.Odometry(sylva.Config(), source=src, use_imu=False)
    res = [lidar_only.register(f) for f in src.frames(15)]
    assert not any(r.imu_used for r in res)
    assert_same_trajectory(tmp_path / "trajectory.tum", lidar_only, res)


def test_kitti_trajectory_matches_cli(cli, shared, tmp_path):
    cli("odometry", shared / "kitti00", "--out", tmp_path)
    odo, results = python_trajectory(shared / "kitti00")
    assert_same_trajectory(tmp_path / "trajectory.tum", odo, results)


def test_register_from_arrays_equals_register_from_frames(sequence):
    src = sylva.open(str(sequence))
    a = sylva.Odometry(source=src)
    b = sylva.Odometry(sylva.OdometryConfig(), T_base_lidar=src.T_base_lidar, T_base_imu=src.T_base_imu)
    for f in src.frames(8):
        ra = a.register(f)
        rb = b.register(f.points.astype(np.float32).astype(np.float64), f.times, imu=f.imu, stamp=f.stamp)
        # Extrinsics through a 4 x 4 matrix differ from the source's in the last bits only.
        np.testing.assert_allclose(ra.pose, rb.pose, atol=1e-6)


def test_two_odometry_objects_on_two_threads(sequence):
    src = sylva.open(str(sequence))
    frames = list(src.frames(20))
    reference = sylva.Odometry(source=src)
    for f in frames:
        reference.register(f)
    expected = reference.poses

    results, in_call_ticks, ticks = {}, [], [0]
    stop = threading.Event()

    def ticker():  # pure Python: runs only while no thread holds the GIL in a long call
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.0005)

    def worker(name):
        odo = sylva.Odometry(source=src)
        for f in frames:
            before = ticks[0]
            odo.register(f)
            in_call_ticks.append(ticks[0] - before)
        results[name] = odo.poses

    t = threading.Thread(target=ticker)
    t.start()
    workers = [threading.Thread(target=worker, args=(n,)) for n in ("a", "b")]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    stop.set()
    t.join()
    for name in ("a", "b"):
        np.testing.assert_array_equal(results[name], expected)
    # With the GIL released the ticker advances during most registrations.
    assert sum(1 for n in in_call_ticks if n > 0) > len(in_call_ticks) // 2, in_call_ticks
