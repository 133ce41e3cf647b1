"""Bad arrays raise ValueError with a clear message; outputs are zero-copy views."""

import numpy as np
import pytest

import strux
from conftest import plane_scene


@pytest.fixture(scope="module")
def scene():
    depth, K = plane_scene()
    rgb = np.zeros(depth.shape + (3,), np.uint8)
    return rgb, depth, K


@pytest.fixture()
def pipe():
    return strux.Pipeline()


def test_wrong_depth_dtype_and_shape(pipe, scene):
    rgb, depth, K = scene
    with pytest.raises(ValueError, match=r"depth: expected a 2-D uint16 \(raw\) or float32 "
                                         r"\(metres\) array, got float64 array of shape \(240, 320\)"):
        pipe.process(rgb, depth.astype(np.float64), K)
    with pytest.raises(ValueError, match=r"depth: .*got uint16 array of shape \(240, 320, 1\)"):
        pipe.process(rgb, depth[..., None], K)
    with pytest.raises(ValueError, match=r"depth: expected .* got list"):
        pipe.process(rgb, depth.tolist(), K)


def test_rgb_labels_confidence_checked(pipe, scene):
    rgb, depth, K = scene
    with pytest.raises(ValueError, match=r"rgb: expected .* of shape \(240, 320, 3\) .* got shape \(240, 320, 4\)"):
        pipe.process(np.zeros((240, 320, 4), np.uint8), depth, K)
    with pytest.raises(ValueError, match=r"rgb: expected an \(H, W, 3\) uint8 RGB array, got float32"):
        pipe.process(rgb.astype(np.float32), depth, K)
    with pytest.raises(ValueError, match=r"labels: .*shape \(240, 320\).*got shape \(120, 160\)"):
        pipe.process(rgb, depth, K, labels=np.zeros((120, 160), np.uint16))
    with pytest.raises(ValueError, match=r"labels: expected a 2-D uint8 or uint16 array of class ids, got int64"):
        pipe.process(rgb, depth, K, labels=np.zeros((240, 320), np.int64))
    with pytest.raises(ValueError, match=r"confidence: values must be in \[0, 1\]"):
        pipe.process(rgb, depth, K, labels=np.zeros((240, 320), np.uint16),
                     confidence=np.full((240, 320), 2.0, np.float32))
    with pytest.raises(ValueError, match=r"class id 999 .* outside class map 'nyu40'"):
        pipe.process(rgb, depth, K, labels=np.full((240, 320), 999, np.uint16))


def test_non_contiguous_arrays(pipe, scene):
    rgb, depth, K = scene
    wide = np.zeros((240, 640), np.uint16)
    wide[:, ::2] = depth
    with pytest.raises(ValueError, match=r"depth: array is not C-contiguous .*ascontiguousarray"):
        pipe.process(rgb, wide[:, ::2], K)
    with pytest.raises(ValueError, match="rgb: array is not C-contiguous"):
        pipe.process(np.zeros((240, 320, 6), np.uint8)[:, :, ::2], depth, K)
    with pytest.raises(ValueError, match="depth: array is not C-contiguous"):
        strux.detect_planes(np.asfortranarray(depth), K)


def test_nan_in_intrinsics_and_pose(pipe, scene):
    rgb, depth, K = scene
    bad_K = K.copy()
    bad_K[0, 0] = np.nan
    with pytest.raises(ValueError, match=r"K: element 0 is not finite"):
        pipe.process(rgb, depth, bad_K)
    with pytest.raises(ValueError, match=r"K: expected a 3x3 intrinsic matrix or \(fx, fy, cx, cy\), got"):
        pipe.process(rgb, depth, K[:2])
    with pytest.raises(ValueError, match=r"K: .*no skew"):
        pipe.process(rgb, depth, K + np.array([[0, 1.0, 0], [0, 0, 0], [0, 0, 0]]))
    with pytest.raises(ValueError, match="K: fx and fy must be non-zero"):
        pipe.process(rgb, depth, (0.0, 300.0, 160.0, 120.0))
    pose = np.eye(4)
    pose[1, 3] = np.inf
    with pytest.raises(ValueError, match=r"pose: element 7 is not finite"):
        pipe.process(rgb, depth, K, pose=pose)
    with pytest.raises(ValueError, match=r"pose: the rotation part is not a rotation"):
        pipe.process(rgb, depth, K, pose=np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match=r"pose: expected a 4x4 camera-to-world matrix"):
        pipe.process(rgb, depth, K, pose=np.eye(3))
    with pytest.raises(ValueError, match=r"depth_scale: expected raw units per metre > 0"):
        pipe.process(rgb, depth, K, depth_scale=float("nan"))
    with pytest.raises(ValueError, match=r"gravity: element 1 is not finite"):
        strux.Pipeline(gravity=(0.0, float("nan"), 1.0))


def test_a_bad_call_leaves_the_pipeline_usable(pipe, scene):
    rgb, depth, K = scene
    with pytest.raises(ValueError):
        pipe.process(rgb, depth.astype(np.int32), K)
    with pytest.raises(ValueError):  # raised inside the C++ pipeline
        pipe.process(rgb, depth, K, labels=np.full(depth.shape, 999, np.uint16))
    first = pipe.process(rgb, depth, K)
    assert len(first.components) >= 1
    assert first.frame_index == 0, "a rejected call must not use up a frame number"
    assert pipe.process(rgb, depth, K).frame_index == 1


def test_outputs_are_zero_copy_read_only_views(pipe, scene):
    rgb, depth, K = scene
    frame = strux.Frame(rgb, depth, K)
    a, b = frame.depth, frame.depth
    assert np.shares_memory(a, b) and not a.flags.writeable
    np.testing.assert_array_equal(a, depth)
    result = pipe.process(frame)
    m1, m2 = result.mask, result.mask
    assert m1.dtype == np.uint16 and np.shares_memory(m1, m2)
    plane = result.planes[0]
    assert plane.inlier_pixels.dtype == np.int32 and np.shares_memory(plane.inlier_pixels, plane.inlier_pixels)
    del result, frame  # the arrays keep their C++ owner alive
    assert int(m1.max()) >= 1 and a.shape == (240, 320)
