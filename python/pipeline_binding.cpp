/// \file pipeline_binding.cpp
/// strux.Pipeline (pipeline::Pipeline on numpy frames, the GIL released while a frame is
/// processed) and strux.detect_planes (stage 1 alone).
#include <pybind11/stl.h>

#include <chrono>
#include <mutex>

#include "backends/labels/class_map_yaml.hpp"
#include "python/arrays.hpp"
#include "python/results.hpp"
#include "strux/detection/plane_detector.hpp"

namespace strux::python {
namespace {

using FramePtr = std::shared_ptr<const RgbdFrame>;

/// A class map from a preset name / YAML path or a strux.ClassMap.
semantics::ClassMap ClassMapFrom(const py::handle& classes) {
  if (py::isinstance<py::str>(classes)) return io::LoadClassMap(classes.cast<std::string>());
  if (py::isinstance<semantics::ClassMap>(classes)) {
    auto map = classes.cast<semantics::ClassMap>();
    map.Validate();
    return map;
  }
  throw py::type_error(
      "classes: expected a preset name, a class-map YAML path or a "
      "strux.ClassMap, got " +
      DescribeObject(classes));
}

/// A pipeline::Pipeline for Python: one frame at a time (a mutex, since the GIL is released
/// while a frame is processed and the pipeline keeps sequence state).
class PyPipeline {
 public:
  PyPipeline(const std::optional<pipeline::PipelineConfig>& config, const py::object& classes,
             const py::object& gravity)
      : pipe_(config.value_or(pipeline::PipelineConfig{}), ClassMapFrom(classes),
              DirectionFromObject(gravity, "gravity")) {}

  /// The pipeline on `frame` with `labels`, without the GIL.
  std::shared_ptr<FrameRecord> Process(FramePtr frame, const semantics::LabelMap& labels) {
    auto record = std::make_shared<FrameRecord>();
    record->frame = std::move(frame);
    py::gil_scoped_release no_gil;
    std::lock_guard<std::mutex> lock(mutex_);
    record->result = pipe_.ProcessFrame(*record->frame, labels);
    return record;
  }

  /// Milliseconds of each of `repeats` ProcessFrame calls on `frame`, timed in C++ (the peer of
  /// the Python-level timing in the overhead benchmark).
  std::vector<double> TimeProcessFrame(const RgbdFrame& frame, const semantics::LabelMap& labels,
                                       int repeats) {
    std::vector<double> ms;
    py::gil_scoped_release no_gil;
    std::lock_guard<std::mutex> lock(mutex_);
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const pipeline::FrameResult r = pipe_.ProcessFrame(frame, labels);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    return ms;
  }

  void Reset() {
    std::lock_guard<std::mutex> lock(mutex_);
    pipe_.Reset();
    next_index_ = 0;
  }
  /// The index of the next frame numbered in call order; Advance() after it was processed, so
  /// that a rejected call does not leave a gap.
  size_t next_index() const { return next_index_; }
  void Advance() { ++next_index_; }
  const pipeline::Pipeline& pipe() const { return pipe_; }

 private:
  pipeline::Pipeline pipe_;
  std::mutex mutex_;
  size_t next_index_ = 0;
};

/// The labels of `frame`'s size.
semantics::LabelMap LabelsFor(const RgbdFrame& f, const py::handle& labels,
                              const py::object& confidence) {
  return LabelsFromArrays(labels, confidence, f.depth.width(), f.depth.height());
}

constexpr const char* kProcessDoc =
    R"(Runs the whole pipeline on one frame and returns a FrameResult.

rgb: (H, W, 3) uint8 or None; depth: (H, W) uint16 raw (depth_scale raw units per metre, 1000 =
millimetres) or float32 metres; K: 3x3 intrinsics or (fx, fy, cx, cy), pixels; labels: (H, W)
uint8/uint16 class ids of the pipeline's class map, or None (walls and floors from geometry alone);
confidence: (H, W) float32 in [0, 1] or uint8 (255 = certain), or None; pose: 4x4
camera-to-world matrix or None. Arrays must be C-contiguous with these dtypes and shapes
(ValueError otherwise). Frames are numbered in call order unless `index` is given. Call in frame
order: the pipeline carries the floor height and free-top verdicts from frame to frame. The GIL
is released while the frame is processed.)";

void BindPipelineClass(py::module_& m) {
  py::class_<PyPipeline>(m, "Pipeline",
                         "The per-frame pipeline of strux (plane detection, semantic validation, "
                         "fusion, structural checks), as `strux detect --segmenter ...` runs it.")
      .def(py::init<const std::optional<pipeline::PipelineConfig>&, const py::object&,
                    const py::object&>(),
           py::arg("config") = py::none(), py::arg("classes") = "nyu40",
           py::arg("gravity") = py::none(),
           "config: PipelineConfig (None: defaults); classes: class map of the labels given to "
           "process() (preset name, YAML path or ClassMap; default 'nyu40'); gravity: unit "
           "gravity (x, y, z) in the world frame of the poses (a Dataset's `gravity`), or None "
           "to estimate up from the planes.")
      // The strux.Frame overload first: it fails fast on its first argument's type, while the
      // array overload would report a bad array for a Frame given positionally.
      .def(
          "process",
          [](PyPipeline& p, const std::shared_ptr<RgbdFrame>& frame, const py::object& labels,
             const py::object& confidence) {
            const semantics::LabelMap l = LabelsFor(*frame, labels, confidence);
            return p.Process(frame, l);
          },
          py::arg("frame"), py::arg("labels") = py::none(), py::arg("confidence") = py::none(),
          "Runs the pipeline on a strux.Frame (from open_dataset or Frame(...)), without copying "
          "its images; labels and confidence as in the array form below.")
      .def(
          "process",
          [](PyPipeline& p, const py::object& rgb, const py::object& depth, const py::object& K,
             const py::object& labels, const py::object& confidence, const py::object& pose,
             double depth_scale, double timestamp, std::optional<size_t> index) {
            auto frame = std::make_shared<RgbdFrame>(FrameFromArrays(
                rgb, depth, K, pose, depth_scale, timestamp, index.value_or(p.next_index())));
            const semantics::LabelMap l = LabelsFor(*frame, labels, confidence);
            auto result = p.Process(std::move(frame), l);
            if (!index) p.Advance();
            return result;
          },
          py::arg("rgb"), py::arg("depth"), py::arg("K"), py::arg("labels") = py::none(),
          py::arg("confidence") = py::none(), py::arg("pose") = py::none(),
          py::arg("depth_scale") = 1000.0, py::arg("timestamp") = 0.0,
          py::arg("index") = py::none(), kProcessDoc)
      .def("reset", &PyPipeline::Reset,
           "Forgets the sequence state (floor height, free-top memory, gravity estimate) and "
           "restarts the frame numbering.")
      .def_property_readonly(
          "config", [](const PyPipeline& p) { return p.pipe().config(); },
          "A copy of the validated PipelineConfig.")
      .def_property_readonly("class_map", [](const PyPipeline& p) { return p.pipe().class_map(); })
      .def(
          "_time_process_frame",
          [](PyPipeline& p, const std::shared_ptr<RgbdFrame>& frame, const py::object& labels,
             const py::object& confidence, int repeats) {
            return p.TimeProcessFrame(*frame, LabelsFor(*frame, labels, confidence), repeats);
          },
          py::arg("frame"), py::arg("labels") = py::none(), py::arg("confidence") = py::none(),
          py::arg("repeats") = 1,
          "Benchmark support: milliseconds of each of `repeats` C++ ProcessFrame calls on "
          "`frame`, timed in C++ (no Python in the loop).");
}

/// The detector config of `config`: a PlaneDetectorConfig, or a PipelineConfig's detector and
/// sensor.
std::pair<detection::PlaneDetectorConfig, SensorConfig> DetectorConfigs(
    const py::handle& config, const std::optional<SensorConfig>& sensor) {
  if (config.is_none()) return {{}, sensor.value_or(SensorConfig{})};
  if (py::isinstance<detection::PlaneDetectorConfig>(config)) {
    return {config.cast<detection::PlaneDetectorConfig>(), sensor.value_or(SensorConfig{})};
  }
  if (py::isinstance<pipeline::PipelineConfig>(config)) {
    const auto& p = config.cast<const pipeline::PipelineConfig&>();
    return {p.detector, sensor.value_or(p.sensor)};
  }
  throw py::type_error("config: expected a PlaneDetectorConfig, a PipelineConfig or None, got " +
                       DescribeObject(config));
}

PlaneDetection DetectPlanes(const py::object& depth, const py::object& K, double depth_scale,
                            const py::object& config, const std::optional<SensorConfig>& sensor) {
  const auto [detector_config, sensor_config] = DetectorConfigs(config, sensor);
  auto frame = std::make_shared<RgbdFrame>(
      FrameFromArrays(py::none(), depth, K, py::none(), depth_scale, 0.0, 0));
  auto record = std::make_shared<FrameRecord>();
  {
    py::gil_scoped_release no_gil;
    detection::PlaneDetector detector(detector_config, sensor_config);
    const auto t0 = std::chrono::steady_clock::now();
    auto detection = detector.Detect(frame->depth, frame->camera);
    auto& r = record->result;
    r.timings.detect_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.width = detection.width;
    r.height = detection.height;
    r.inlier_stride_px = detection.stride_px;
    r.planes = std::move(detection.planes);
  }
  record->frame = std::move(frame);
  return PlaneDetection{record};
}

}  // namespace

void BindPipeline(py::module_& m) {
  BindPipelineClass(m);
  m.def("detect_planes", &DetectPlanes, py::arg("depth"), py::arg("K"),
        py::arg("depth_scale") = 1000.0, py::arg("config") = py::none(),
        py::arg("sensor") = py::none(),
        "Stage 1 alone: the planes of one depth image (as `strux detect` without --segmenter). "
        "depth: (H, W) uint16 raw with `depth_scale` raw units per metre, or float32 metres; K: "
        "3x3 or (fx, fy, cx, cy); config: PlaneDetectorConfig, or a PipelineConfig (its "
        "detector and sensor sections); sensor: SensorConfig overriding the noise model and "
        "range. Returns a PlaneDetectionResult. The GIL is released while it runs.");
}

}  // namespace strux::python
