"""Configs as Python objects: attributes are the YAML keys, assignments are validated with the
C++ messages, YAML round trips and the CLI's own config files load."""

import copy
import pickle

import pytest
import yaml

import strux


def test_attributes_are_the_yaml_keys_at_every_level():
    cfg = strux.PipelineConfig()
    doc = yaml.safe_load(cfg.to_yaml())

    def check(obj, section, path):
        assert set(section) == set(obj.to_dict()), path
        for key, value in section.items():
            attr = getattr(obj, key)
            if isinstance(value, dict):
                check(attr, value, f"{path}.{key}")
            elif isinstance(attr, float):
                assert attr == pytest.approx(float(value)), f"{path}.{key}"

    check(cfg, doc, "")
    assert cfg.detector.method == "organized"
    assert isinstance(cfg.detector.organized, strux.OrganizedConfig)


def test_nested_assignment_changes_the_parent():
    cfg = strux.PipelineConfig()
    cfg.detector.method = "ransac"
    cfg.sensor.max_depth_m = 4.5
    assert "method: ransac" in cfg.to_yaml()
    assert cfg.to_dict()["sensor"]["max_depth_m"] == 4.5


def test_bad_value_raises_the_cpp_message_and_changes_nothing():
    cfg = strux.PipelineConfig()
    before = cfg.sensor.min_depth_m
    with pytest.raises(ValueError, match=r"sensor\.min_depth_m: must be finite and >= 0"):
        cfg.sensor.min_depth_m = -1.0
    assert cfg.sensor.min_depth_m == before
    # The same message as the YAML loader's (which wraps the C++ Validate message).
    with pytest.raises(strux.InputError, match=r"sensor\.min_depth_m: must be finite and >= 0"):
        strux.PipelineConfig.from_yaml("sensor:\n  min_depth_m: -1\n")


def test_wrong_types_and_enum_names():
    cfg = strux.PipelineConfig()
    with pytest.raises(TypeError, match="expected a number, got str"):
        cfg.sensor.max_depth_m = "far"
    with pytest.raises(TypeError, match="expected bool"):
        cfg.detector.organized.regrow = 1
    with pytest.raises(TypeError, match="expected an int, got float"):
        cfg.detector.organized.cell_size_samples = 5.5
    with pytest.raises(ValueError, match=r"unknown value 'hough' \(valid: organized, ransac\)"):
        cfg.detector.method = "hough"
    with pytest.raises(AttributeError):
        cfg.detector.no_such_field = 1


def test_keyword_construction_and_update_validate_once():
    det = strux.PlaneDetectorConfig(method="ransac", ransac={"max_planes": 7})
    assert det.method == "ransac" and det.ransac.max_planes == 7
    cfg = strux.PipelineConfig()
    cfg.update({"sensor": {"min_depth_m": 0.5, "max_depth_m": 5.0}})
    assert (cfg.sensor.min_depth_m, cfg.sensor.max_depth_m) == (0.5, 5.0)
    with pytest.raises(ValueError, match="unknown field"):
        cfg.update({"sensor": {"no_such": 1}})
    with pytest.raises(ValueError):
        strux.SensorConfig(min_depth_m=-2.0)


def test_yaml_dict_pickle_and_copy_round_trips():
    cfg = strux.PipelineConfig()
    cfg.detector.method = "ransac"
    cfg.validation.camera_height_m = 1.25
    assert strux.PipelineConfig.from_yaml(cfg.to_yaml()) == cfg
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    other = copy.deepcopy(cfg)
    other.detector.method = "organized"
    assert cfg.detector.method == "ransac"
    assert strux.PipelineConfig(**cfg.to_dict()) == cfg
    assert strux.PipelineConfig() != cfg


def test_loads_the_config_the_cli_saved(synth_seq, tmp_path):
    from conftest import run_strux

    out = tmp_path / "det"
    run_strux("detect", "--dataset", f"tum:{synth_seq}", "--frames", "0:1", "--method", "ransac",
              "--segmenter", "none", "--out", out, "--quiet")
    cfg = strux.PipelineConfig.load(str(out / "pipeline_config.yaml"))
    assert cfg.detector.method == "ransac"
    assert cfg.to_yaml() == strux.PipelineConfig.from_yaml((out / "pipeline_config.yaml").read_text()).to_yaml()


def test_class_map_is_a_config_too():
    nyu = strux.ClassMap.preset("nyu40")
    assert nyu.num_classes > 0 and nyu.wall
    with pytest.raises(ValueError, match="presets|valid"):
        strux.ClassMap.preset("nope")
    assert "nyu40" in strux.ClassMap.presets()


def test_help_is_useful():
    doc = strux.Pipeline.process.__doc__
    assert "depth" in doc and "GIL" in doc
    assert "default" in strux.SensorConfig.max_depth_m.__doc__
