"""open_dataset frames, strux.Map and its scene graph against `strux map`, and a shared real
frame."""

import json

import numpy as np
import pytest

import strux
from conftest import labels_of, run_strux


def test_dataset_frames(synth_seq):
    ds = strux.open_dataset(f"tum:{synth_seq}")
    assert len(ds) == 6
    f = ds[0]
    assert f.rgb.dtype == np.uint8 and f.rgb.shape == f.depth.shape + (3,)
    assert f.depth.dtype == np.uint16 and f.depth_scale > 0
    assert f.K.shape == (3, 3) and f.K[2, 2] == 1.0
    assert f.pose.shape == (4, 4)
    np.testing.assert_allclose(f.pose[:3, :3] @ f.pose[:3, :3].T, np.eye(3), atol=1e-6)
    np.testing.assert_allclose(f.depth_m(), np.where(f.depth > 0, f.depth / f.depth_scale, 0), rtol=1e-6)
    assert [fr.index for fr in ds] == list(range(6))
    assert [fr.timestamp for fr in ds] == sorted(fr.timestamp for fr in ds)
    assert ds[-1].index == 5
    with pytest.raises(IndexError):
        ds[6]


def test_bad_dataset_names_the_folder(tmp_path):
    with pytest.raises(strux.BadDatasetError, match=str(tmp_path / "missing")):
        strux.open_dataset(f"tum:{tmp_path / 'missing'}")
    with pytest.raises(ValueError):
        strux.open_dataset("nokind:/tmp")


def test_map_scene_graph_equals_the_cli(synth_seq, tmp_path):
    out = tmp_path / "map"
    run_strux("map", "--dataset", f"tum:{synth_seq}", "--segmenter", "labels", "--labels",
              synth_seq / "label_pred", "--out", out, "--quiet")
    cli_graph = json.loads((out / "scene_graph.json").read_text())

    ds = strux.open_dataset(f"tum:{synth_seq}")
    pipe = strux.Pipeline(gravity=ds.gravity)
    m = strux.Map(gravity=ds.gravity)
    for frame in ds:
        ids = m.add(pipe.process(frame, labels=labels_of(synth_seq, frame)))
        assert all(i >= -1 for i in ids)
    assert m.frames_mapped == 6 and m.frames_unposed == 0
    graph = m.scene_graph()
    assert graph == cli_graph
    assert len(graph["components"]) > 0
    assert m.scene_graph() == graph  # may be called repeatedly


def test_unposed_frames_are_counted_not_mapped():
    from conftest import plane_scene

    depth, K = plane_scene()
    m = strux.Map()
    m.add(strux.Pipeline().process(None, depth, K))
    assert (m.frames_mapped, m.frames_unposed) == (0, 1)
    assert m.scene_graph()["components"] == []


def test_a_shared_redkitchen_frame(redkitchen):
    ds = strux.open_dataset(f"7scenes:{redkitchen}")
    assert len(ds) == 50 and ds.gravity is not None
    result = strux.Pipeline(gravity=ds.gravity).process(ds[0])
    assert "floor" in [c.label for c in result.components]
    floor = next(c for c in result.components if c.label == "floor")
    assert floor.mask.sum() > 1000
