"""The examples run: batch.py on two synthetic sequences on a Dask cluster (a local one, and a
running scheduler given by address), and detect_and_plot.py on a shared frame."""

import csv
import json
import os
import subprocess
import sys

import pytest

from conftest import SOURCE, make_synth, read_jsonl, read_png, run_strux

EXAMPLES = SOURCE / "examples" / "python"


@pytest.fixture(scope="module")
def two_sequences(tmp_path_factory):
    root = tmp_path_factory.mktemp("batch_root")
    make_synth(root / "a_apartment", frames=4, seed=3)
    make_synth(root / "nested" / "b_furnished", frames=4, seed=4, preset="furnished")
    return root


def run_example(*args):
    p = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                       env=os.environ.copy(), timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def cli_counts(seq, out):
    """Walls, floors and the scene graph of `strux map` with the same labels and confidence."""
    run_strux("map", "--dataset", f"tum:{seq}", "--segmenter", "labels", "--labels",
              seq / "label_pred", "--confidence", seq / "confidence", "--out", out, "--quiet")
    comps = [c["label"] for r in read_jsonl(out / "components.jsonl") for c in r["components"]]
    graph = json.loads((out / "scene_graph.json").read_text())
    return comps.count("wall"), comps.count("floor"), graph


def check_summary(root, out, tmp_path):
    with open(out / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["sequence"] for r in rows] == [str(root / "a_apartment"),
                                            str(root / "nested" / "b_furnished")]
    assert (out / "summary.md").read_text().count("\n") == 2 + len(rows)
    for row in rows:
        seq = root / os.path.relpath(row["sequence"], root)
        walls, floors, graph = cli_counts(seq, tmp_path / seq.name)
        assert row["error"] == ""
        assert (int(row["frames"]), int(row["labels"])) == (4, 4)
        assert (int(row["walls"]), int(row["floors"])) == (walls, floors)
        assert int(row["map_components"]) == len(graph["components"])
        assert json.loads((out / seq.relative_to(root) / "scene_graph.json").read_text()) == graph


def test_batch_on_a_local_cluster(two_sequences, tmp_path):
    out = tmp_path / "out"
    log = run_example(EXAMPLES / "batch.py", two_sequences, "--out", out, "--workers", "2",
                      "--no-processes")
    assert "2 sequences" in log
    check_summary(two_sequences, out, tmp_path)


def test_batch_on_a_running_scheduler(two_sequences, tmp_path):
    from dask.distributed import LocalCluster

    # A scheduler another process can reach (tcp; an in-process cluster defaults to inproc://).
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                      host="127.0.0.1", dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        out = tmp_path / "out"
        run_example(EXAMPLES / "batch.py", two_sequences, "--out", out, "--scheduler",
                    cluster.scheduler_address)
    check_summary(two_sequences, out, tmp_path)


def test_detect_and_plot_on_a_shared_frame(redkitchen, tmp_path):
    png = tmp_path / "kitchen.png"
    log = run_example(EXAMPLES / "detect_and_plot.py", "--dataset", f"7scenes:{redkitchen}",
                      "--frame", "0", "--out", png)
    assert "floor" in log
    img = read_png(png)
    assert img.shape[:2] == (1000, 1300) and img.std() > 10
