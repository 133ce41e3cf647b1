"""detect_planes and Pipeline on a scene built in code: a floor and a wall seen by a level camera."""

import numpy as np
import pytest

import strux
from conftest import plane_scene


@pytest.fixture(scope="module")
def scene():
    return plane_scene()


def test_detect_planes_finds_the_floor_and_the_wall(scene):
    depth, K = scene
    res = strux.detect_planes(depth, K, depth_scale=1000.0)
    assert len(res) >= 2
    normals = [p.normal for p in res.planes[:2]]
    wall = min(normals, key=lambda n: n[2])  # facing the camera: (0, 0, -1)
    floor = min(normals, key=lambda n: n[1])  # above it: (0, -1, 0)
    np.testing.assert_allclose(wall, [0, 0, -1], atol=0.02)
    np.testing.assert_allclose(floor, [0, -1, 0], atol=0.02)
    ds = sorted(p.d for p in res.planes[:2])
    assert ds == pytest.approx([1.4, 4.0], abs=0.02)
    # The mask paints plane id + 1 where the inliers are; inlier pixels index the image.
    p0 = res.planes[0]
    assert p0.mask.shape == depth.shape and p0.mask.sum() >= p0.inliers
    assert np.all(res.mask.ravel()[p0.inlier_pixels] == 1)
    assert res.to_json()["planes"][0]["inliers"] == p0.inliers


def test_float_metres_give_the_same_planes(scene):
    depth, K = scene
    a = strux.detect_planes(depth, K)
    b = strux.detect_planes(depth.astype(np.float32) / 1000.0, (K[0, 0], K[1, 1], K[0, 2], K[1, 2]))
    assert len(a) == len(b)
    for pa, pb in zip(a.planes, b.planes):
        np.testing.assert_allclose(pa.plane, pb.plane, atol=1e-3)


def test_detect_planes_takes_a_config(scene):
    depth, K = scene
    cfg = strux.PipelineConfig()
    cfg.detector.method = "ransac"
    res = strux.detect_planes(depth, K, config=cfg)
    assert len(res) >= 2
    cfg.sensor.max_depth_m = 3.0  # the wall (4 m) and most of the floor are out of range
    assert len(strux.detect_planes(depth, K, config=cfg)) < len(res)


def test_pipeline_labels_the_wall_and_the_floor_from_geometry(scene):
    depth, K = scene
    result = strux.Pipeline().process(None, depth, K)
    labels = sorted(c.label for c in result.components)
    assert labels == ["floor", "wall"]
    for c in result.components:
        assert c.mask.dtype == bool and c.mask.shape == depth.shape
        assert np.array_equal(c.mask, result.mask == c.id + 1)
        assert c.plane_world is None
    floor = next(c for c in result.components if c.label == "floor")
    assert floor.d == pytest.approx(1.4, abs=0.02)
    assert result.to_json()["components"][floor.id]["label"] == "floor"


def test_semantic_labels_decide(scene):
    depth, K = scene
    nyu = strux.ClassMap.preset("nyu40")
    labels = np.full(depth.shape, nyu.wall[0], np.uint16)  # everything called wall
    result = strux.Pipeline(classes="nyu40").process(None, depth, K, labels=labels)
    assert result.has_segmentation
    assert [c.label for c in result.components] == ["wall"]
    assert result.rejected and all(isinstance(r.reason, str) and r.reason for r in result.rejected)


def test_pose_gives_world_planes(scene):
    depth, K = scene
    pose = np.eye(4)
    pose[2, 3] = 1.4  # camera 1.4 m along world z
    result = strux.Pipeline().process(None, depth, K, pose=pose)
    assert result.pose is not None and np.allclose(result.pose, pose)
    assert all(c.plane_world is not None for c in result.components)
