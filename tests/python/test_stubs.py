"""The type stubs match the module: every public name is stubbed, and the generated part (one
class per config section, from the C++ VisitFields) is what python/make_stubs.py writes now."""

import importlib.util
import pathlib

import strux
import strux._strux as ext
from conftest import SOURCE

STUB = SOURCE / "python" / "strux" / "_strux.pyi"


def load_generator():
    spec = importlib.util.spec_from_file_location("make_stubs", SOURCE / "python" / "make_stubs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_stubs_are_up_to_date():
    assert STUB.read_text() == load_generator().stubs(), (
        "python/strux/_strux.pyi is stale: run PYTHONPATH=build/python /usr/bin/python3 "
        "python/make_stubs.py")


def test_every_public_name_is_stubbed():
    text = STUB.read_text()
    for name in dir(ext):
        if not name.startswith("_"):
            assert f"class {name}" in text or f"def {name}(" in text, name
    assert set(strux.__all__) >= {"Pipeline", "Map", "open_dataset", "detect_planes", "PipelineConfig"}
