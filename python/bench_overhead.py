#!/usr/bin/env python3
"""The Python module's overhead over the C++ API, on one shared frame, in one run.

    PYTHONPATH=build/python /usr/bin/python3 python/bench_overhead.py \
        [--dataset 7scenes:../shared/data/redkitchen-150-199] [--frame 0] [--rounds 60]

Warm (in one process): per round, the same frame goes once through Pipeline.process() from
numpy arrays (timed in Python with perf_counter: argument checks, the copy into the C++ images,
the pipeline, the result object), once through Pipeline.process(frame) (a strux.Frame: no
copy), and once through the C++ ProcessFrame call alone, timed in C++
(Pipeline._time_process_frame). Every pipeline is reset before each call, so each call is the
first frame of a sequence, as in the cold runs.

Cold (a new process each run, interleaved): build/bin/strux-py-overhead-peer, the same work
through the C++ API in a program of its own, wall time from launch to exit (loading its shared
libraries and reading the frame included), against (1) `import strux` + open + process one
frame timed inside a fresh interpreter that has numpy imported, and (2) the whole
`python3 -c "import strux; ...process one frame"` process, interpreter and numpy included.
"""

import argparse
import pathlib
import statistics
import subprocess
import sys
import time

# This folder holds the package's sources (no extension): import the built one.
HERE = pathlib.Path(__file__).resolve().parent
sys.path = [p for p in sys.path if pathlib.Path(p or ".").resolve() != HERE]
import numpy as np  # noqa: E402

import strux  # noqa: E402

DEFAULT = "7scenes:" + str(HERE.parents[1] / "shared" / "data" / "redkitchen-150-199")


def startup_ms(repeats):
    """Median wall times (ms) of a fresh `python3 -c CODE` for the parts of a cold start: the
    interpreter alone, `import strux` (which loads the same shared libraries as the C++ peer) and
    `import numpy` (loaded with the first array strux returns)."""
    codes = {"interpreter": "pass", "import strux": "import strux", "import numpy": "import numpy"}
    runs = {name: [] for name in codes}
    for _ in range(repeats):
        for name, code in codes.items():
            runs[name].append(run_ms([sys.executable, "-c", code])[0])
    return {name: statistics.median(v) for name, v in runs.items()}


COLD_PY = ("import sys, strux; ds = strux.open_dataset(sys.argv[1]); "
           "r = strux.Pipeline(gravity=ds.gravity).process(ds[int(sys.argv[2])]); "
           "print(len(r.components))")


# The same work timed inside the fresh process, from before `import strux` to the result:
# what `import strux` and one frame cost a user whose interpreter (and numpy, which every
# caller of a numpy API has imported) is already running.
COLD_PY_INNER = ("import sys, time, numpy; t0 = time.perf_counter(); import strux; "
                 "ds = strux.open_dataset(sys.argv[1]); "
                 "r = strux.Pipeline(gravity=ds.gravity).process(ds[int(sys.argv[2])]); "
                 "print(len(r.components), (time.perf_counter() - t0) * 1e3)")


def run_ms(cmd):
    """Wall time of `cmd` from launch to exit (ms) and its stdout."""
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return (time.perf_counter() - t0) * 1e3, p.stdout


def cold_ms(args):
    """Median wall times (ms) of the Python one-frame script and the C++ peer, interleaved;
    both must find the same number of components."""
    peer = pathlib.Path(args.peer) if args.peer else HERE.parent / "build" / "bin" / "strux-py-overhead-peer"
    py, inner, cpp = [], [], []
    for _ in range(args.cold_runs):
        ms_py, out_py = run_ms([sys.executable, "-c", COLD_PY, args.dataset, str(args.frame)])
        _, out_inner = run_ms([sys.executable, "-c", COLD_PY_INNER, args.dataset, str(args.frame)])
        ms_cpp, out_cpp = run_ms([str(peer), args.dataset, str(args.frame)])
        assert out_py.split()[0] == out_cpp.split()[0] == out_inner.split()[0], (out_py, out_cpp)
        py.append(ms_py)
        inner.append(float(out_inner.split()[1]))
        cpp.append(ms_cpp)
    return statistics.median(py), statistics.median(inner), statistics.median(cpp)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", default=DEFAULT)
    p.add_argument("--frame", type=int, default=0)
    p.add_argument("--rounds", type=int, default=60)
    p.add_argument("--cold-runs", type=int, default=7)
    p.add_argument("--peer", help="strux-py-overhead-peer (default: build/bin/)")
    args = p.parse_args()

    ds = strux.open_dataset(args.dataset)
    frame = ds[args.frame]
    rgb, depth, K, pose = np.array(frame.rgb), np.array(frame.depth), frame.K, frame.pose
    pipes = [strux.Pipeline(gravity=ds.gravity) for _ in range(3)]
    py_arrays, py_frame, cpp = [], [], []
    for _ in range(args.rounds):
        for pipe in pipes:
            pipe.reset()
        t0 = time.perf_counter()
        pipes[0].process(rgb, depth, K, pose=pose, depth_scale=frame.depth_scale)
        py_arrays.append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        pipes[1].process(frame)
        py_frame.append((time.perf_counter() - t0) * 1e3)
        cpp.extend(pipes[2]._time_process_frame(frame, repeats=1))
    m_arr, m_frame, m_cpp = (statistics.median(x) for x in (py_arrays, py_frame, cpp))
    print(f"{ds}, frame {frame.index}, geometry only; warm: {args.rounds} rounds")
    print("| path | median ms/frame | vs C++ |")
    print("|---|---|---|")
    print(f"| C++ Pipeline::ProcessFrame (timed in C++) | {m_cpp:.2f} | 1.000 |")
    print(f"| Python process(rgb, depth, K, pose=...) from numpy | {m_arr:.2f} | {m_arr / m_cpp:.3f} |")
    print(f"| Python process(frame) (strux.Frame) | {m_frame:.2f} | {m_frame / m_cpp:.3f} |")
    c_py, c_inner, c_cpp = cold_ms(args)
    print(f"| cold: `import strux` + open + process(ds[i]), timed in the fresh process | "
          f"{c_inner:.1f} | {c_inner / c_cpp:.3f} |")
    print(f"| cold: python3 -c 'import strux; ... process(ds[i])' (whole process) | {c_py:.1f} | "
          f"{c_py / c_cpp:.3f} |")
    print(f"| cold: strux-py-overhead-peer, C++ API (whole process) | {c_cpp:.1f} | 1.000 |")
    parts = startup_ms(args.cold_runs)
    print("cold start, median ms of `python3 -c ...`: " +
          ", ".join(f"{name} {ms:.0f}" for name, ms in parts.items()))


if __name__ == "__main__":
    main()
