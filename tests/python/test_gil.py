"""The GIL is released while a frame is processed.

With a switch interval far longer than the test, a Python thread can only run while the main
thread has released the GIL itself (the interpreter never preempts it). So a counter thread
that advances during Pipeline.process() and detect_planes() shows that they release it, and
one that cannot advance during a pure-Python busy loop shows that the test can tell."""

import sys
import threading
import time

import numpy as np
import pytest

import strux
from conftest import plane_scene


class Counter(threading.Thread):
    def __init__(self):
        super().__init__(daemon=True)
        self.count = 0
        self.running = True

    def run(self):
        while self.running:
            self.count += 1
            time.sleep(0.0002)  # releases the GIL, so the main thread gets it back at once


@pytest.fixture()
def counter():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    c = Counter()
    c.start()
    try:
        yield c
    finally:
        c.running = False
        c.join()
        sys.setswitchinterval(old)


def advance_during(counter, work):
    before = counter.count
    work()
    return counter.count - before


def test_the_counter_cannot_run_while_python_holds_the_gil(counter):
    def busy():
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 0.05:
            pass

    assert advance_during(counter, busy) == 0


def test_process_releases_the_gil(counter):
    depth, K = plane_scene(640, 480, f=300.0)
    pipe = strux.Pipeline()
    assert advance_during(counter, lambda: [pipe.process(None, depth, K) for _ in range(5)]) > 0
    assert advance_during(counter, lambda: [strux.detect_planes(depth, K) for _ in range(5)]) > 0


def test_two_pipelines_run_concurrently_in_threads():
    depth, K = plane_scene(640, 480, f=300.0)
    pipes = [strux.Pipeline(), strux.Pipeline()]
    results = [[], []]

    def work(i):
        for _ in range(4):
            results[i].append(pipes[i].process(None, depth, K))

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # Both threads' results are whole and identical to each other (no shared state was touched).
    a = [r.to_json()["components"] for r in results[0]]
    b = [r.to_json()["components"] for r in results[1]]
    assert len(a) == 4 and a == b
