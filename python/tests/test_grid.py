"""sylva.SemanticGrid against `sylva grid`: the same layers, cell for cell, on the same frames."""

import numpy as np
import pytest

import sylva

FRAMES = 20


@pytest.fixture(scope="module")
def cli_layers(cli, sequence, tmp_path_factory):
    out = tmp_path_factory.mktemp("grid")
    report = cli.report("grid", sequence, "--out", out, "--poses", "gt", "--no-eval", "--frames", FRAMES)
    return report, {p.stem: np.load(p) for p in (out / "layers").glob("*.npy")}


def python_grid(sequence, frames=FRAMES):
    src = sylva.open(str(sequence))
    cfg = sylva.Config()
    min_range = max(cfg.map.min_range, src.info["lidar_min_range"])
    cfg.grid.min_range = max(cfg.grid.min_range, min_range)
    grid = sylva.SemanticGrid(cfg, robot_height=src.info["robot_height"])
    for f in src.frames(frames):
        world, origin, index = sylva.deskew(f, min_range=min_range)  # the simulator's poses, as --poses gt
        grid.integrate(world, origin, labels=f.fields["label"][index])
        grid.update(f.truth_pose[:3, 3])
    return grid


def test_layers_match_cli(cli_layers, sequence):
    report, want = cli_layers
    grid = python_grid(sequence)
    layers = grid.layers()
    assert set(layers) == set(want)
    assert report["grid"]["resolution_m"] == grid.resolution
    for name, arr in want.items():
        assert layers[name].shape == arr.shape == (grid.size, grid.size)
        np.testing.assert_array_equal(layers[name], arr, err_msg=name)
    assert np.isfinite(layers["ground"]).sum() > 1000 and np.nanmax(layers["obstacle"]) == 1.0


def test_layer_access_and_move(sequence):
    grid = python_grid(sequence, frames=3)
    names = grid.layer_names
    assert "merged" in names and any(n.startswith("log_odds_") for n in names)
    assert set(grid.layers(all=True)) == set(names)
    g = grid.layer("ground")
    assert g.dtype == np.float32 and type(g.base).__name__ == "PyCapsule"
    o = grid.origin.copy()
    grid.move_to(grid.origin * grid.resolution + 1000.0)
    assert (grid.origin != o).any()
    assert np.isnan(grid.layer("ground")).all()  # every cell entered the window anew
    with pytest.raises(ValueError):
        grid.layer("no such layer")
