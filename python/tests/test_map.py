"""sylva.VdbMap against `sylva map`: the same voxel counts from the same odometry, deskew and
label scores; queries by point and box; .vdb save / load."""

import numpy as np
import pytest

import sylva

FRAMES = 20


@pytest.fixture(scope="module")
def cli_map(cli, sequence, tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    return out, cli.report("map", sequence, "--out", out, "--no-eval", "--frames", FRAMES)


@pytest.fixture(scope="module")
def py_map(sequence):
    src = sylva.open(str(sequence))
    cfg = sylva.Config()
    odo = sylva.Odometry(cfg, source=src)
    vdb = sylva.VdbMap(cfg)
    min_range = max(cfg.map.min_range, src.info["lidar_min_range"])
    for f in src.frames(FRAMES):
        reg = odo.register(f)
        world, origin, index = sylva.deskew(f, reg, min_range=min_range)
        scores = sylva.label_scores(f.fields["label"][index])
        vdb.integrate(world, origin, scores)
    return vdb


def test_voxel_counts_match_cli(cli_map, py_map):
    _, report = cli_map
    m = report["map"]
    assert py_map.num_occupied == m["voxels_occupied"]
    assert py_map.num_known == m["voxels_known"]
    occ = py_map.occupied_voxels()
    assert int((occ["p_traversability"] > 0.5).sum()) == m["voxels_traversable"]
    assert m["voxels_occupied"] > 1000


def test_cli_vdb_loads_and_agrees(cli_map, py_map, tmp_path):
    out, report = cli_map
    loaded = sylva.VdbMap.load(str(out / "map.vdb"))
    assert loaded.num_occupied == py_map.num_occupied and loaded.num_known == py_map.num_known
    a, b = loaded.occupied_voxels(), py_map.occupied_voxels()
    np.testing.assert_array_equal(a["keys"], b["keys"])
    np.testing.assert_allclose(a["p_occupancy"], b["p_occupancy"], atol=1e-6)
    py_map.save(str(tmp_path / "m.vdb"))
    again = sylva.VdbMap.load(str(tmp_path / "m.vdb"))
    assert again.num_known == py_map.num_known


def test_queries_by_point_and_box(py_map):
    occ = py_map.occupied_voxels()
    centers = occ["centers"][:500]
    p = py_map.occupancy(centers)
    assert p.shape == (len(centers),) and (p > 0.5).all()
    np.testing.assert_allclose(p, occ["p_occupancy"][:500], atol=1e-6)
    assert (py_map.state(centers) == 2).all()
    assert py_map.traversable(centers).dtype == np.bool_
    t = py_map.traversability(centers)
    assert t.shape == (len(centers),)
    lo, hi = centers.min(axis=0), centers.min(axis=0) + 2.0
    box = py_map.query_box(lo, hi)
    assert len(box["keys"]) > 0
    assert (box["centers"] >= lo - py_map.voxel_size).all() and (box["centers"] <= hi + py_map.voxel_size).all()
    inside = ((occ["centers"] >= lo - 1e-9) & (occ["centers"] <= hi)).all(axis=1)
    assert (box["state"] == 2).sum() >= 1 and (box["state"] == 2).sum() <= len(box["keys"])
    far = py_map.occupancy(np.array([[1e4, 1e4, 1e4]]))
    assert far[0] == 0.5 and np.isnan(py_map.traversability(np.array([[1e4, 1e4, 1e4]])))[0]
    assert inside.sum() >= 1
