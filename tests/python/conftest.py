"""Shared fixtures of the Python module's tests: the strux CLI of the same build, small
synthetic sequences made by `strux synth`, and the shared real frames when present."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

STRUX_BIN = os.environ.get("STRUX_BIN", "")
SHARED = pathlib.Path(os.environ.get("STRUX_SHARED_DATA_DIR", "/nonexistent"))
SOURCE = pathlib.Path(os.environ.get("STRUX_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


def run_strux(*args):
    """Runs the strux CLI of this build; fails the test with its stderr when it fails."""
    if not STRUX_BIN or not os.path.exists(STRUX_BIN):
        pytest.skip("STRUX_BIN (the strux CLI of this build) is not set")
    p = subprocess.run([STRUX_BIN, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"strux {' '.join(map(str, args))} failed:\n{p.stderr}"
    return p.stdout


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def read_png(path):
    """A PNG as a numpy array with its own dtype (uint16 for 16-bit grey)."""
    from PIL import Image

    with Image.open(path) as im:
        if im.mode in ("I;16", "I;16B", "I"):
            return np.array(im).astype(np.uint16)
        return np.array(im)


def make_synth(out_dir, frames, seed=1, preset="apartment"):
    run_strux("synth", "--preset", preset, "--frames", frames, "--seed", seed, "--out", out_dir)
    return out_dir


@pytest.fixture(scope="session")
def synth_seq(tmp_path_factory):
    """A 6-frame synthetic furnished room (TUM layout, ground-truth poses, label_pred/,
    confidence/): walls, floors and furniture planes that the pipeline rejects."""
    return make_synth(tmp_path_factory.mktemp("synth") / "furnished", frames=6, preset="furnished")


@pytest.fixture(scope="session")
def redkitchen():
    """The shared 7-Scenes frames 150-199, or a clean skip when they are absent."""
    d = SHARED / "redkitchen-150-199"
    if not (d / "camera-intrinsics.txt").exists():
        pytest.skip(f"shared data not found: {d}")
    return d


def labels_of(seq_dir, frame, kind="label_pred"):
    """The synth label (or confidence) image of `frame`, matched by its colour file name."""
    return read_png(pathlib.Path(seq_dir) / kind / pathlib.Path(frame.color_name).with_suffix(".png").name)


def plane_scene(width=320, height=240, f=150.0, wall_m=4.0):
    """Depth (uint16 mm) of a level camera 1.4 m above a floor facing a wall `wall_m` ahead, and
    its K. Camera frame: x right, y down, z forward; floor y = 1.4, wall z = wall_m."""
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    cx, cy = (width - 1) / 2, (height - 1) / 2
    ry = (v - cy) / f
    z_wall = np.full(u.shape, wall_m)
    with np.errstate(divide="ignore"):
        z_floor = np.where(ry > 1e-6, 1.4 / ry, np.inf)
    z = np.minimum(z_wall, z_floor)
    depth = np.round(z * 1000).astype(np.uint16)
    K = np.array([[f, 0, cx], [0, f, cy], [0, 0, 1.0]])
    return depth, K
