#!/usr/bin/env python3
"""Gravity check of `strux detect` output against a synthetic sequence's true gravity.

Usage: scripts/gravity_labels_check.py GT_DIR PRED_DIR [GT_DIR PRED_DIR ...]

GT_DIR is a `strux synth` folder (gravity.txt: world-frame gravity; groundtruth.txt: camera to
world poses, TUM format), PRED_DIR a `strux detect` output (components.jsonl). Run it on
output made WITHOUT gravity (a copy of GT_DIR without gravity.txt, and also without
groundtruth.txt for unposed frames) to see what the pipeline's own up estimate does.

Per pair, and summed over all pairs, prints:
  walls      wall components;   horiz_walls: share whose world normal is within 45 deg of
             vertical (horizontal surfaces labelled wall)
  floors     floor components;  vert_floors: count whose world normal is more than 45 deg from
             vertical (vertical surfaces labelled floor)
  up_err     median / 95th percentile angle between the frame's up_cam and the true up, degrees,
             and the share of frames more than 10 deg off
  sources    frames per up_source
A component's world normal is its normal_world when the output has one (posed), else its
camera normal rotated by the ground-truth pose of the frame (matched by timestamp).
"""
import bisect
import json
import math
import sys
from collections import Counter


def read_numbers(path):
    with open(path) as f:
        return [float(x) for line in f if not line.startswith("#") for x in line.split()]


def quat_to_matrix(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]


def read_poses(path):
    stamps, rots = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = [float(x) for x in line.split()]
            stamps.append(v[0])
            rots.append(quat_to_matrix(*v[4:8]))
    return stamps, rots


def rotate(R, v):
    return [sum(R[i][k] * v[k] for k in range(3)) for i in range(3)]


def rotate_t(R, v):
    return [sum(R[k][i] * v[k] for k in range(3)) for i in range(3)]


def angle_deg(a, b):
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    c = sum(x * y for x, y in zip(a, b)) / (na * nb)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def nearest(stamps, t):
    i = bisect.bisect_left(stamps, t)
    best = min((j for j in (i - 1, i) if 0 <= j < len(stamps)), key=lambda j: abs(stamps[j] - t))
    return best if abs(stamps[best] - t) < 0.01 else None


def check(gt, pred):
    g = read_numbers(gt + "/gravity.txt")
    up = [-x for x in g]
    stamps, rots = read_poses(gt + "/groundtruth.txt")
    s = Counter()
    errs = []
    with open(pred + "/components.jsonl") as f:
        for line in f:
            if not line.strip():
                continue
            rec = json.loads(line)
            k = nearest(stamps, rec["timestamp"])
            if k is None:
                s["no_pose"] += 1
                continue
            R = rots[k]
            s["frames"] += 1
            s["src_" + rec.get("up_source", "?")] += 1
            errs.append(angle_deg(rec["up_cam"], rotate_t(R, up)))
            for c in rec["components"]:
                n = c.get("normal_world") or rotate(R, c["normal"])
                tilt = angle_deg(n, up)
                tilt = min(tilt, 180.0 - tilt)  # 0: horizontal surface, 90: vertical
                if c["label"] == "wall":
                    s["walls"] += 1
                    s["horiz_walls"] += tilt < 45.0
                elif c["label"] == "floor":
                    s["floors"] += 1
                    s["vert_floors"] += tilt > 45.0
    return s, errs


def line(name, s, errs):
    errs = sorted(errs)
    med = errs[len(errs) // 2] if errs else float("nan")
    p95 = errs[min(len(errs) - 1, int(0.95 * len(errs)))] if errs else float("nan")
    off = sum(e > 10.0 for e in errs) / max(1, len(errs))
    share = 100.0 * s["horiz_walls"] / max(1, s["walls"])
    src = " ".join("%s=%d" % (k[4:], v) for k, v in sorted(s.items()) if k.startswith("src_"))
    return ("%-40s walls %5d horiz_walls %5d (%5.2f %%)  floors %4d vert_floors %3d  "
            "up_err med %5.1f p95 %5.1f >10deg %5.1f %%  [%s]" %
            (name, s["walls"], s["horiz_walls"], share, s["floors"], s["vert_floors"], med, p95,
             100.0 * off, src))


def main(argv):
    if len(argv) < 3 or len(argv) % 2 == 0:
        sys.exit(__doc__)
    total, all_errs = Counter(), []
    for gt, pred in zip(argv[1::2], argv[2::2]):
        s, errs = check(gt, pred)
        print(line(pred, s, errs))
        total.update(s)
        all_errs += errs
    if len(argv) > 3:
        print(line("TOTAL", total, all_errs))


if __name__ == "__main__":
    main(sys.argv)
