"""strux: walls and floors in RGB-D frames, from Python.

The per-frame pipeline of strux (plane detection, semantic validation, fusion, structural
checks), the building map and its 3D scene graph, and the dataset readers, on numpy arrays:

    import strux
    ds = strux.open_dataset("7scenes:../shared/data/redkitchen-150-199")
    pipe = strux.Pipeline(gravity=ds.gravity)
    result = pipe.process(ds[0])               # or pipe.process(rgb, depth, K, labels=...)
    for c in result.components:
        print(c.label, c.plane, c.mask.sum())

Every config section is a class named after its C++ struct (PipelineConfig, SensorConfig,
PlaneDetectorConfig, ...) whose attributes are the YAML keys. See docs/python.md for the whole
API. Built by the strux CMake build into build/python (PYTHONPATH=build/python) and installed by
`cmake --install`.
"""

from ._strux import *  # noqa: F401,F403  (the whole API lives in the extension)
from ._strux import __version__  # noqa: F401

__all__ = sorted(name for name in dir() if not name.startswith("_")) + ["__version__"]
