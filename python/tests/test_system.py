"""sylva.run against the CLI's report; config objects against `sylva config`; errors against the
CLI's messages."""

import numpy as np
import pytest

import sylva


def test_run_odometry_report_matches_cli(cli, sequence, tmp_path):
    want = cli.report("odometry", sequence, "--out", tmp_path / "cli", "--frames", 10)
    got = sylva.run(str(sequence), str(tmp_path / "py"), command="odometry", frames=10)
    for key in ("command", "frames", "source", "poses", "imu"):
        assert got[key] == want[key], key
    assert (tmp_path / "py" / "trajectory.tum").read_text() == (tmp_path / "cli" / "trajectory.tum").read_text()


def test_run_full_system_with_config_dict(sequence, tmp_path):
    got = sylva.run(str(sequence), str(tmp_path), frames=5, config={"map": {"voxel_size": 0.2}}, grid=False)
    assert got["command"] == "run" and got["frames"] == 5 and got["map"]["voxel_size_m"] == 0.2
    assert (tmp_path / "map.vdb").exists()
    assert sylva.VdbMap.load(str(tmp_path / "map.vdb")).num_occupied == got["map"]["voxels_occupied"]


def test_config_yaml_is_the_clis(cli, tmp_path):
    text = cli("config").stdout
    assert sylva.default_config_yaml() == text
    body = "".join(l + "\n" for l in text.splitlines() if not l.startswith("#"))
    assert sylva.Config().to_yaml() == body
    cfg = sylva.Config.from_yaml("odometry:\n  voxel_size: 2.0\ngrid:\n  elevation:\n    sigma_min: 0.05\n")
    assert cfg.odometry.voxel_size == 2.0 and cfg.grid.elevation.sigma_min == 0.05
    assert sylva.Config.from_yaml(cfg.to_yaml()) == cfg
    cfg.map.voxel_size = 0.25  # a section edits its parent in place
    assert "voxel_size: 0.25" in cfg.to_yaml()
    (tmp_path / "c.yaml").write_text(cfg.to_yaml())
    assert sylva.Config.load(str(tmp_path / "c.yaml")) == cfg
    assert sylva.OdometryConfig(voxel_size=1.0, use_imu=False).to_dict()["use_imu"] is False
    assert sylva.Config(grid={"resolution": 0.2}).grid.resolution == 0.2
    assert "voxel_size" in sylva.MapConfig.fields


def test_config_errors_are_the_clis(cli, sequence, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("odometry:\n  voxel_sise: 1.0\n")
    want = cli.error("odometry", sequence, "--out", tmp_path / "o", "--config", bad)
    with pytest.raises(ValueError) as e:
        sylva.Config.load(str(bad))
    assert str(e.value) == want
    bad.write_text("map:\n  voxel_size: -1\n")
    want = cli.error("map", sequence, "--out", tmp_path / "o", "--config", bad)
    with pytest.raises(ValueError) as e:
        sylva.Config.load(str(bad))
    assert str(e.value) == want
    with pytest.raises(ValueError, match="unknown config key 'nope'"):
        sylva.OdometryConfig(nope=1)


def test_file_errors_are_oserror_with_the_clis_message(cli, tmp_path):
    missing = tmp_path / "missing.ply"
    want = cli.error("info", missing)
    with pytest.raises(OSError) as e:
        sylva.read(missing)
    assert str(e.value) == want and isinstance(e.value, sylva.Error) and isinstance(e.value, ValueError)
    with pytest.raises(OSError):
        sylva.open(str(missing))
    with pytest.raises(OSError):
        sylva.Classifier.load(str(tmp_path / "none.pt"))
    want = cli.error("odometry", missing, "--out", tmp_path / "o")
    with pytest.raises(OSError) as e:
        sylva.run(str(missing), str(tmp_path / "o"), command="odometry")
    assert str(e.value) == want


def test_bad_input_is_valueerror_not_a_crash(sequence, tmp_path):
    junk = tmp_path / "junk.ply"
    junk.write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(ValueError):
        sylva.read(junk)
    odo = sylva.Odometry()
    for bad in (np.zeros((10, 2)), np.zeros(7), "points", np.zeros((5, 3, 1))):
        with pytest.raises(ValueError):
            odo.register(bad)
    with pytest.raises(ValueError):
        odo.register(np.zeros((10, 3)), times=np.zeros(9))
    with pytest.raises(ValueError):
        odo.register(np.zeros((10, 3)), imu=np.zeros((3, 6)))
    with pytest.raises(ValueError):
        sylva.Odometry(sylva.OdometryConfig(voxel_size=-1))
    with pytest.raises(ValueError):
        sylva.VdbMap().integrate(np.zeros((4, 3)), [0, 0])
    with pytest.raises(ValueError):
        sylva.VdbMap().integrate(np.zeros((4, 3)), [0, 0, 0], scores=np.zeros(3))
    with pytest.raises(ValueError):
        sylva.SemanticGrid(sylva.GridConfig())  # no robot height
    with pytest.raises(ValueError):
        sylva.run(str(sequence), str(tmp_path / "r"), command="nope")
    with pytest.raises(ValueError):
        sylva.Odometry(T_base_lidar=np.eye(3))
    grid = sylva.SemanticGrid(robot_height=1.0)
    for bad in ([np.nan, 0, 0], [1e300, 0, 0]):
        with pytest.raises(ValueError):
            grid.update(bad)
    with pytest.raises(ValueError):
        grid.move_to([np.inf, 0])
    vdb = sylva.VdbMap()
    vdb.integrate(np.random.default_rng(1).random((100, 3)) + [1, 0, 0], [0, 0, 0])
    assert len(vdb.query_box([-1e12] * 3, [1e12] * 3)["keys"]) == vdb.num_known
    with pytest.raises(ValueError):
        vdb.integrate(np.zeros((3, 3)), [np.nan, 0, 0])
    with pytest.raises(IndexError):
        sylva.open(str(sequence)).read_scan(10**6)
