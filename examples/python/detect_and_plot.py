#!/usr/bin/env python3
"""Walls and floors of one RGB-D frame, plotted: a notebook-style walk through the strux module.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/detect_and_plot.py \
        [--dataset 7scenes:../shared/data/redkitchen-150-199] [--frame 0] [--out kitchen.png]

Loads a frame of a dataset (the shared 7-Scenes kitchen by default), runs the pipeline on it
(geometry only: no segmentation network is needed), prints what it found and why the other
planes were rejected, and saves a figure: the colour image, the depth, the components filled in
their class colour with their id, and the rejected planes with their reasons. Without a
segmentation (pass labels= to process() for one) strux labels planes from geometry alone, so
cupboard fronts count as walls: see docs/segmentation.md.
"""

# %% Setup: Agg renders to files (no display needed).
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import strux  # noqa: E402

DEFAULT_DATASET = "7scenes:" + str(
    pathlib.Path(__file__).resolve().parents[2].parent / "shared" / "data" / "redkitchen-150-199")
CLASS_COLOURS = {"wall": (0.95, 0.55, 0.15), "floor": (0.20, 0.55, 0.95)}


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", default=DEFAULT_DATASET, help="KIND:DIR (default: %(default)s)")
    p.add_argument("--frame", type=int, default=0, help="frame index in the dataset")
    p.add_argument("--out", default="detect_and_plot.png", help="PNG to write")
    return p.parse_args()


def overlay(rgb, result):
    """The colour image with every component blended in its class colour."""
    img = rgb.astype(np.float32) / 255.0
    for c in result.components:
        img[c.mask] = 0.45 * img[c.mask] + 0.55 * np.array(CLASS_COLOURS[c.label])
    return img


def rejected_layer(rgb, result):
    """The colour image darkened, with each rejected plane's pixels in grey; and where to put
    each one's reason."""
    img = 0.5 * rgb.astype(np.float32) / 255.0
    notes = []
    for r in result.rejected:
        m = result.planes[r.plane_index].mask
        img[m] = 0.35 * img[m] + 0.65 * np.array((0.85, 0.85, 0.85))
        v, u = np.nonzero(m)
        if len(u):
            notes.append((np.median(u), np.median(v), f"{r.reason} ({r.label})"))
    return img, notes


def label(ax, u, v, text, colour, size):
    ax.text(u, v, text, ha="center", va="center", fontsize=size, color="white",
            bbox=dict(facecolor=colour, alpha=0.85, edgecolor="none", pad=2))


def plot(frame, result, out):
    fig, axes = plt.subplots(2, 2, figsize=(13, 10), constrained_layout=True)
    (ax_rgb, ax_depth), (ax_comp, ax_rej) = axes
    ax_rgb.imshow(frame.rgb)
    ax_rgb.set_title(f"frame {frame.index}: colour")
    im = ax_depth.imshow(np.ma.masked_equal(frame.depth_m(), 0.0), cmap="viridis")
    fig.colorbar(im, ax=ax_depth, label="depth (m); blank = no measurement", shrink=0.8)
    ax_depth.set_title("depth")
    ax_comp.imshow(overlay(frame.rgb, result))
    for c in result.components:
        v, u = np.nonzero(c.mask)
        label(ax_comp, np.median(u), np.median(v), f"{c.label} {c.id}", CLASS_COLOURS[c.label], 11)
    handles = [plt.Rectangle((0, 0), 1, 1, color=col) for col in CLASS_COLOURS.values()]
    ax_comp.legend(handles, list(CLASS_COLOURS), loc="lower right")
    ax_comp.set_title(f"{len(result.components)} components (walls and floors)")
    img, notes = rejected_layer(frame.rgb, result)
    ax_rej.imshow(img)
    for u, v, text in notes:
        label(ax_rej, u, v, text, "0.25", 9)
    ax_rej.set_title(f"{len(result.rejected)} rejected planes: reason (label)")
    for ax in axes.ravel():
        ax.set_axis_off()
    fig.savefig(out, dpi=100)
    plt.close(fig)


# %% Load, run, report, plot.
def main():
    args = parse_args()
    ds = strux.open_dataset(args.dataset)
    frame = ds[args.frame]
    print(f"{ds}: frame {frame.index}, {frame.depth.shape[1]}x{frame.depth.shape[0]}, K =\n{frame.K}")

    pipe = strux.Pipeline(gravity=ds.gravity)  # geometry only: no labels given
    result = pipe.process(frame)
    print(result, f"in {result.timings['pipeline_ms']:.1f} ms")
    for c in result.components:
        n, d = c.normal, c.d
        print(f"  {c.label:5s} {c.id}: n = ({n[0]:+.3f}, {n[1]:+.3f}, {n[2]:+.3f}), d = {d:.3f} m, "
              f"{int(c.mask.sum())} pixels, score {c.score:.2f}")
    for r in result.rejected:
        print(f"  rejected {r.label:5s} plane {r.plane_index}: {r.reason}")
    plot(frame, result, args.out)
    print(f"-> {args.out}")


if __name__ == "__main__":
    main()
