#!/usr/bin/env python3
"""strux on many sequences at once, as tasks on a Dask distributed cluster.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/batch.py ROOT --out OUT \
        [--scheduler ADDRESS] [--workers N] [--threads-per-worker T] [--no-processes] \
        [--config pipeline.yaml] [--classes nyu40] [--no-map]

Every folder under ROOT that strux can open as a dataset (TUM, ScanNet, 7-Scenes; what
`strux detect --dataset DIR` accepts without a KIND: prefix) is one task: the per-frame pipeline
over all its frames, with label images when the sequence has them (`label_pred/` +
`confidence/`, as `strux synth` writes them), and the building map and scene graph when its
frames are posed. The tasks run on a LocalCluster by default, or on the running scheduler at
ADDRESS (e.g. tcp://10.0.0.5:8786), whose workers must be able to import strux and read ROOT.

Writes OUT/summary.csv and OUT/summary.md (one row per sequence) and OUT/<name>/scene_graph.json
per mapped sequence. Each worker thread processes one sequence at a time; strux releases the GIL
while it works, so threads of one worker process run in parallel.
"""

import argparse
import csv
import os
import pathlib
import statistics
import sys
import time

COLUMNS = [
    "sequence", "frames", "skipped", "labels", "walls", "floors", "rejected",
    "median_pipeline_ms", "map_components", "rooms", "corridors", "doors", "wall_s", "worker",
    "error",
]


def find_sequences(root):
    """Folders under `root` (root included) that strux opens as a dataset, without descending
    into a dataset's own folders."""
    import strux

    found = []
    for dirpath, dirnames, _ in os.walk(root):
        try:
            strux.open_dataset(dirpath, load_color=False)
        except ValueError:  # strux.BadDatasetError: not a sequence (yet)
            dirnames.sort()
            continue
        found.append(pathlib.Path(dirpath))
        dirnames.clear()
    return sorted(found)


def read_label_png(path):
    from PIL import Image
    import numpy as np

    with Image.open(path) as im:
        a = np.array(im)
    return a.astype(np.uint16) if a.dtype != np.uint8 else a


def frame_labels(seq, frame):
    """(labels, confidence) of a frame from label_pred/ and confidence/, or (None, None)."""
    stem = pathlib.Path(frame.color_name).stem + ".png"
    labels = seq / "label_pred" / stem
    if not frame.color_name or not labels.exists():
        return None, None
    conf = seq / "confidence" / stem
    return read_label_png(labels), (read_label_png(conf) if conf.exists() else None)


def process_sequence(seq, config_yaml, classes, with_map):
    """One task: the pipeline (and the map) over every frame of `seq`. Returns (row, graph)."""
    import socket
    import threading

    import strux

    seq = pathlib.Path(seq)
    row = dict.fromkeys(COLUMNS, "")
    row.update(sequence=str(seq), worker=f"{socket.gethostname()}/{threading.current_thread().name}")
    t0 = time.perf_counter()
    cfg = strux.PipelineConfig.from_yaml(config_yaml) if config_yaml else strux.PipelineConfig()
    ds = strux.open_dataset(str(seq))
    pipe = strux.Pipeline(cfg, classes=classes, gravity=ds.gravity)
    building = strux.Map(cfg, gravity=ds.gravity) if with_map else None
    counts = dict(frames=0, skipped=0, labels=0, walls=0, floors=0, rejected=0)
    pipeline_ms = []
    for i in range(len(ds)):
        try:
            frame = ds[i]
        except strux.BadFrameError:  # as `strux detect`: warn (here: count) and skip
            counts["skipped"] += 1
            continue
        labels, confidence = frame_labels(seq, frame)
        result = pipe.process(frame, labels=labels, confidence=confidence)
        counts["frames"] += 1
        counts["labels"] += labels is not None
        counts["walls"] += sum(c.label == "wall" for c in result.components)
        counts["floors"] += sum(c.label == "floor" for c in result.components)
        counts["rejected"] += len(result.rejected)
        pipeline_ms.append(result.timings["pipeline_ms"])
        if building is not None:
            building.add(result)
    row.update(counts)
    row["median_pipeline_ms"] = round(statistics.median(pipeline_ms), 2) if pipeline_ms else ""
    graph = None
    if building is not None and building.frames_mapped > 0:
        graph = building.scene_graph()
        rooms = graph.get("rooms", [])
        row.update(map_components=len(graph["components"]),
                   rooms=sum(r.get("type") == "room" for r in rooms),
                   corridors=sum(r.get("type") == "corridor" for r in rooms),
                   doors=len(graph.get("doors", [])))
    row["wall_s"] = round(time.perf_counter() - t0, 2)
    return row, graph


def failed_row(seq, error):
    row = dict.fromkeys(COLUMNS, "")
    row.update(sequence=str(seq), error=f"{type(error).__name__}: {error}")
    return row


def write_summary(rows, out):
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with open(out / "summary.md", "w") as f:
        f.write("| " + " | ".join(COLUMNS) + " |\n")
        f.write("|" + "---|" * len(COLUMNS) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[c]) for c in COLUMNS) + " |\n")


def connect(args):
    """A client of the scheduler at --scheduler, or of a new LocalCluster."""
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=args.threads_per_worker,
                           processes=not args.no_processes, dashboard_address=None)
    return Client(cluster), cluster


def run(args):
    from dask.distributed import as_completed

    import json

    root, out = pathlib.Path(args.root), pathlib.Path(args.out)
    sequences = find_sequences(root)
    if not sequences:
        sys.exit(f"batch.py: no sequence found under {root}")
    config_yaml = pathlib.Path(args.config).read_text() if args.config else ""
    client, cluster = connect(args)
    try:
        futures = {client.submit(process_sequence, str(s), config_yaml, args.classes,
                                 not args.no_map, pure=False): s for s in sequences}
        rows = {}
        for fut in as_completed(futures):
            seq = futures[fut]
            try:
                row, graph = fut.result()
            except Exception as e:  # one bad sequence does not stop the batch
                rows[seq] = failed_row(seq, e)
                print(f"batch.py: {seq}: {e}", file=sys.stderr)
                continue
            rows[seq] = row
            if graph is not None:
                name = seq.relative_to(root) if seq != root else pathlib.Path(seq.name)
                (out / name).mkdir(parents=True, exist_ok=True)
                (out / name / "scene_graph.json").write_text(json.dumps(graph))
            print(f"batch.py: {seq}: {row['frames']} frames, {row['walls']} walls, "
                  f"{row['floors']} floors ({row['wall_s']} s on {row['worker']})")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_summary([rows[s] for s in sequences], out)
    print(f"batch.py: {len(sequences)} sequences -> {out / 'summary.csv'}, {out / 'summary.md'}")
    return 0 if all(not r["error"] for r in rows.values()) else 1


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("root", help="folder with the sequences (searched recursively)")
    p.add_argument("--out", required=True, help="output folder (summary.csv, summary.md)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: local)")
    p.add_argument("--workers", type=int, default=2, help="local cluster: worker count")
    p.add_argument("--threads-per-worker", type=int, default=1, help="local cluster: threads")
    p.add_argument("--no-processes", action="store_true",
                   help="local cluster: workers as threads of this process")
    p.add_argument("--config", help="pipeline YAML (as strux detect --config)")
    p.add_argument("--classes", default="nyu40", help="class map of the label images")
    p.add_argument("--no-map", action="store_true", help="per-frame pipeline only")
    sys.exit(run(p.parse_args()))


if __name__ == "__main__":
    main()
