#pragma once
/// \file results.hpp
/// The C++ objects behind the Python module's frames and results. A processed frame is one
/// FrameRecord (the frame, the pipeline's FrameResult and its masks, computed on first use),
/// held by shared_ptr: every Python view of it (strux.FrameResult, strux.Component,
/// strux.RejectedPlane, strux.Plane and the numpy arrays they return) keeps it alive, so no
/// array is copied out of it.

#include <pybind11/pybind11.h>

#include <memory>
#include <optional>

#include "strux/geometry/frame.hpp"
#include "strux/pipeline/pipeline.hpp"

namespace strux::python {

namespace py = pybind11;

/// One processed frame.
struct FrameRecord {
  std::shared_ptr<const RgbdFrame> frame;  ///< What was processed (shared with strux.Frame).
  pipeline::FrameResult result;            ///< What the pipeline (or the detector) found.

  /// Component index + 1 per pixel (pipeline::ComponentMask), computed once.
  const Image<uint16_t>& ComponentMask() const;
  /// Geometric plane index + 1 per pixel, on the same stride blocks as ComponentMask.
  const Image<uint16_t>& PlaneMask() const;

 private:
  mutable std::optional<Image<uint16_t>> component_mask_, plane_mask_;
};
using FrameRecordPtr = std::shared_ptr<const FrameRecord>;

/// An element (component, rejected plane, geometric plane) of a FrameRecord.
struct ElementRef {
  FrameRecordPtr record;  ///< Keeps the frame's result alive.
  size_t index = 0;       ///< Index in its list.
};
/// strux.Component.
struct ComponentRef : ElementRef {};
/// strux.RejectedPlane.
struct RejectedRef : ElementRef {};
/// strux.Plane (a geometric plane of stage 1).
struct PlaneRef : ElementRef {};

/// strux.PlaneDetectionResult: a FrameRecord whose result holds only stage 1's planes.
struct PlaneDetection {
  FrameRecordPtr record;
};

/// The Python object that keeps `record` alive, as the base of zero-copy arrays.
py::object Owner(const FrameRecordPtr& record);

/// A bool (H, W) array: true where `raster` equals `value` (a new array).
py::array MaskOf(const Image<uint16_t>& raster, uint16_t value);

/// Registers strux.Plane, strux.Component, strux.RejectedPlane, strux.FrameResult and
/// strux.PlaneDetectionResult (results_binding.cpp).
void BindResults(py::module_& m);
/// Registers strux.Pipeline and strux.detect_planes (pipeline_binding.cpp).
void BindPipeline(py::module_& m);
/// Registers strux.Frame, strux.Dataset and strux.open_dataset (dataset_binding.cpp).
void BindDataset(py::module_& m);
/// Registers strux.Map (map_binding.cpp).
void BindMap(py::module_& m);

}  // namespace strux::python
