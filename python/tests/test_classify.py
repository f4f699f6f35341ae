"""sylva.Classifier against `sylva classify`: the same scores and labels, per point of the file."""

import numpy as np

import sylva


def cli_scores(out, k=0):
    name = f"{k:06d}.bin"
    return (np.fromfile(out / "scores" / name, dtype=np.float32), np.fromfile(out / "labels" / name, dtype=np.uint8))


def test_rellis_scan_scores_match_cli(cli, shared, model, tmp_path):
    scan = shared / "rellis3d" / "000104.bin"
    report = cli.report("classify", scan, "--model", model, "--out", tmp_path)
    want_s, want_l = cli_scores(tmp_path)
    clf = sylva.Classifier.load(str(model))
    assert clf.parameters == report["parameters"]
    points, _ = sylva.read(scan, dtype=np.float64)
    scores, labels = clf.classify(points)
    assert scores.dtype == np.float32 and labels.dtype == np.uint8 and scores.shape == (len(points),)
    np.testing.assert_array_equal(scores, want_s)  # NaN == NaN here
    np.testing.assert_array_equal(labels, want_l)
    assert np.isfinite(scores).sum() > 10000
    # Zero-copy: the arrays adopted the library's vectors.
    for a in (scores, labels):
        assert not a.flags.owndata and type(a.base).__name__ == "PyCapsule"


def test_sequence_frames_match_cli(cli, sequence, model, tmp_path):
    cli("classify", sequence, "--model", model, "--out", tmp_path, "--frames", 3)
    clf = sylva.Classifier.load(str(model))
    for f in sylva.open(str(sequence)).frames(3):
        want_s, want_l = cli_scores(tmp_path, f.index)
        scores, labels = clf.classify(f)
        idx = f.scan_index if f.scan_index is not None else np.arange(len(f))
        np.testing.assert_array_equal(scores, want_s[idx])
        np.testing.assert_array_equal(labels, want_l[idx])
