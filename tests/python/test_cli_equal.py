"""The module gives what the CLI gives: `strux detect` and strux.Pipeline on the same frames of
a synthetic sequence write the same components, rejected planes, planes and masks."""

import pathlib

import numpy as np
import pytest

import strux
from conftest import labels_of, read_jsonl, read_png, run_strux

TIMES = ("time_ms", "segment_ms", "stage_ms")


def without_times(record):
    return {k: v for k, v in record.items() if k not in TIMES}


def python_results(seq, segmenter):
    ds = strux.open_dataset(f"tum:{seq}")
    pipe = strux.Pipeline(classes="nyu40", gravity=ds.gravity)
    results = []
    for frame in ds:
        if segmenter == "labels":
            results.append(pipe.process(frame, labels=labels_of(seq, frame),
                                        confidence=labels_of(seq, frame, "confidence")))
        else:
            results.append(pipe.process(frame))
    return results


@pytest.mark.parametrize("segmenter", ["labels", "none"])
def test_components_planes_and_masks_equal_the_cli(synth_seq, tmp_path, segmenter):
    out = tmp_path / segmenter
    args = ["detect", "--dataset", f"tum:{synth_seq}", "--segmenter", segmenter, "--out", out,
            "--quiet"]
    if segmenter == "labels":
        args += ["--labels", synth_seq / "label_pred", "--confidence", synth_seq / "confidence"]
    run_strux(*args)
    cli_components = read_jsonl(out / "components.jsonl")
    cli_planes = read_jsonl(out / "planes.jsonl")
    results = python_results(synth_seq, segmenter)
    assert len(results) == len(cli_components) == len(cli_planes) > 0
    found = rejected = 0
    for r, cc, cp in zip(results, cli_components, cli_planes):
        assert without_times(r.to_json()) == without_times(cc)
        assert without_times(r.planes_json()) == without_times(cp)
        # The Python objects say what the record says.
        assert [c.label for c in r.components] == [c["label"] for c in cc["components"]]
        assert [x.reason for x in r.rejected] == [x["reason"] for x in cc["rejected"]]
        for c, jc in zip(r.components, cc["components"]):
            np.testing.assert_array_equal(c.plane, jc["normal"] + [jc["d"]])
            assert (c.inliers, c.score) == (jc["inliers"], jc["score"])
        mask = read_png(out / "masks" / f"{cc['frame']:06d}.png")
        np.testing.assert_array_equal(r.mask, mask)
        found += len(r.components)
        rejected += len(r.rejected)
    assert found > 0 and rejected > 0, "the comparison must cover components and rejections"
