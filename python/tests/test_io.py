"""sylva.read / read_cloud / open against `sylva info` and the runner's frames; zero-copy views."""

import json

import numpy as np
import pytest

import sylva


def test_version_matches_cli(cli):
    assert sylva.__version__ == cli("--version").stdout.strip()


def test_read_scan_file_matches_info(cli, sequence):
    scan = sequence / "scans" / "000000.ply"
    points, fields = sylva.read(scan)
    info = json.loads(cli("info", scan, "--json").stdout)
    assert points.dtype == np.float32 and points.shape == (info["points"], 3)
    assert {"time", "ring", "label"} <= set(fields)
    for name, arr in fields.items():
        assert arr.shape == (len(points),), name
    assert fields["time"].dtype == np.float32 and fields["ring"].dtype == np.uint16 and fields["label"].dtype == np.uint16


def test_read_is_zero_copy_where_the_layout_allows(sequence):
    cloud = sylva.read_cloud(str(sequence / "scans" / "000000.ply"))
    pts = cloud.points
    assert pts.dtype == np.float64 and pts.base is cloud and not pts.flags.owndata
    for arr in cloud.fields.values():
        assert arr.base is cloud
    # A write through the view is a write into the library's cloud.
    pts[0, 0] = 123.5
    assert cloud.points[0, 0] == 123.5
    # sylva.read: fields are views of the cloud; float64 points are the library's array itself.
    p64, fields = sylva.read(sequence / "scans" / "000000.ply", dtype=np.float64)
    assert isinstance(p64.base, sylva.Cloud) and fields["time"].base is p64.base
    p32, _ = sylva.read(sequence / "scans" / "000000.ply")
    np.testing.assert_allclose(p32, p64, rtol=1e-6, atol=1e-5)


def test_kitti_and_rellis_scans(shared):
    points, fields = sylva.read(shared / "kitti00" / "velodyne" / "000000.bin")
    assert points.shape[1] == 3 and len(points) > 100000 and "intensity" in fields
    points, fields = sylva.read(shared / "rellis3d" / "000104.bin")
    assert len(points) == 131072


def test_open_sequence_frames_as_the_runner_builds_them(sequence):
    src = sylva.open(str(sequence))
    info = src.info
    assert info["kind"] == "sylva sequence" and info["frames"] == len(src) == 40
    assert info["T_base_lidar"].shape == (4, 4) and info["robot_height"] > 0
    assert "base_trajectory" in src.truth and "scan_end_poses" in src.truth
    frames = list(src)
    assert len(frames) == 40
    imu_total = 0
    for k, f in enumerate(frames):
        assert f.index == k and f.points.shape == (len(f), 3) and f.times is not None
        assert f.points.base is f and f.imu.base is f and f.imu.shape[1] == 7
        assert f.t_start <= f.t_end and f.truth_pose.shape == (4, 4)
        if len(f.imu):
            assert f.imu[-1, 0] <= f.t_end + 1e-9
        imu_total += len(f.imu)
    assert 0 < imu_total <= len(src.imu)
    assert frames[0].images == []


def test_open_camera_sequence_images(tmp_path):
    sylva.simulate(str(tmp_path / "cam"), preset="ugv-trail", frames=2, camera=True)
    src = sylva.open(str(tmp_path / "cam"))
    assert len(src.info["cameras"]) == 1
    f = next(iter(src))
    im = f.images[0]
    assert im["rgb"].ndim == 3 and im["rgb"].shape[2] == 3 and im["rgb"].dtype == np.uint8
    assert im["rgb"].base is f


def test_open_real_recordings(shared):
    src = sylva.open(str(shared / "kitti00"))
    assert src.info["kind"] == "KITTI sequence" and len(src) == 6
    f = next(iter(src))
    assert len(f) > 100000
    pcap = shared / "ouster" / "OS-1-128_v2.3.0_1024x10_lb_n3.pcap"
    src = sylva.open(str(pcap))
    assert src.info["kind"] == "Ouster pcap" and len(src) >= 1 and len(src.imu) > 0
    f = next(iter(src))
    assert len(f) > 1000 and f.times is not None
    src = sylva.open(str(shared / "rellis3d" / "000104.bin"))
    f = next(iter(src))
    assert f.points_in_file == 131072


def test_simulate_matches_cli(cli, tmp_path):
    cli("simulate", "--preset", "backpack-forest", "--frames", 2, "--seed", 5, "--out", tmp_path / "cli")
    sylva.simulate(str(tmp_path / "py"), preset="backpack-forest", frames=2, seed=5)
    for rel in ["scans/000000.ply", "scans/000001.ply", "imu.csv"]:
        a, b = tmp_path / "cli" / rel, tmp_path / "py" / rel
        if a.exists():
            assert a.read_bytes() == b.read_bytes(), rel


def test_cloud_from_arrays_roundtrip(tmp_path):
    pts = np.random.default_rng(0).normal(size=(500, 3))
    c = sylva.Cloud(pts, time=np.linspace(0, 0.1, 500), label=np.arange(500) % 7, extras={"range": np.ones(500)})
    c.write(str(tmp_path / "c.ply"))
    back, fields = sylva.read(tmp_path / "c.ply", dtype=np.float64)
    np.testing.assert_allclose(back, pts, atol=1e-6)
    assert (fields["label"] == np.arange(500) % 7).all() and "range" in fields
