#pragma once
/// \file arrays.hpp
/// numpy <-> strux conversions of the Python module, in one place: checked inputs (dtype, shape,
/// C-contiguity, finite intrinsics and poses; every failure is a ValueError naming the argument,
/// what was expected and what was given) and zero-copy outputs (arrays that view or own a C++
/// buffer).
///
/// Inputs are copied once into the core's images (strux::Image owns its pixels as a
/// std::vector, so a numpy buffer cannot be adopted); outputs are never copied.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "strux/geometry/camera.hpp"
#include "strux/geometry/frame.hpp"
#include "strux/geometry/image.hpp"
#include "strux/semantics/segmenter.hpp"

namespace strux::python {

namespace py = pybind11;

/// Raw units per metre used for float32 depth in metres (TUM's scale: 0.2 mm steps, up to
/// 13.1 m; deeper, non-finite or non-positive depths become "no measurement").
inline constexpr double kFloatDepthScale = 5000.0;

/// Throws py::value_error("NAME: MESSAGE").
[[noreturn]] void ThrowBadArgument(const std::string& name, const std::string& message);

/// "uint16 array of shape (480, 640)", "list", ...: what `obj` is, for messages.
std::string DescribeObject(const py::handle& obj);

/// Depth from a 2-D C-contiguous array: uint16 raw values with `depth_scale` raw units per
/// metre (> 0; 0 and 65535 are "no measurement"), or float32 metres (depth_scale ignored).
DepthImage DepthFromArray(const py::handle& depth, double depth_scale);

/// RGB8 from an (H, W, 3) C-contiguous uint8 array of the depth's size; None gives an empty
/// image (geometry only needs depth).
ColorImage ColorFromArray(const py::handle& rgb, int width, int height);

/// Intrinsics of a width x height image from a 3x3 matrix K or a sequence (fx, fy, cx, cy);
/// finite, fx and fy non-zero, K's skew 0 and last row (0, 0, 1).
PinholeCamera CameraFromK(const py::handle& K, int width, int height);

/// Camera-to-world pose from a 4x4 array (finite, last row (0, 0, 0, 1), rotation orthonormal
/// with determinant 1 within 1e-4); None gives std::nullopt.
std::optional<Eigen::Isometry3d> PoseFromArray(const py::handle& pose);

/// Unit vector from a sequence of 3 finite numbers, not all zero (gravity, up); None gives
/// std::nullopt.
std::optional<Eigen::Vector3d> DirectionFromObject(const py::handle& v, const std::string& name);

/// A label map from class ids (2-D uint8 or uint16) and optional confidence (2-D float32 in
/// [0, 1], or uint8 with 255 = certain, as the labels backend reads it; None: 1 everywhere), both
/// width x height. None labels give an empty map (geometry-only labelling).
semantics::LabelMap LabelsFromArrays(const py::handle& labels, const py::handle& confidence,
                                     int width, int height);

/// A frame from numpy arrays: depth (DepthFromArray), rgb (ColorFromArray, or None), K
/// (CameraFromK), pose (PoseFromArray, or None); ValueError for anything malformed.
RgbdFrame FrameFromArrays(const py::handle& rgb, const py::handle& depth, const py::handle& K,
                          const py::handle& pose, double depth_scale, double timestamp,
                          size_t index);

/// 3x3 K of `camera` (a new float64 array).
py::array KFromCamera(const PinholeCamera& camera);
/// 4x4 float64 matrix of `T` (a new array).
py::array MatrixFromPose(const Eigen::Isometry3d& T);
/// A new float64 array of the coefficients of `v`.
py::array ArrayFromVector(const Eigen::VectorXd& v);

/// Zero-copy read-only view of `data` with `shape` (row-major); `owner` keeps the memory alive
/// (the Python object that owns the C++ buffer).
template <typename T>
py::array ViewOf(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array a = py::array_t<T>(shape, data, owner);
  // Results are shared with the C++ object: read-only, so no write can surprise its users.
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// Zero-copy read-only view of `image` as (H, W) or (H, W, C).
template <typename T>
py::array ImageView(const Image<T>& image, py::handle owner) {
  std::vector<py::ssize_t> shape{image.height, image.width};
  if (image.channels > 1) shape.push_back(image.channels);
  return ViewOf(image.data.data(), shape, owner);
}

/// An array that takes over `values` (moved, not copied) with `shape`.
template <typename T>
py::array ArrayOwning(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(values));
  py::capsule free_when_done(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), free_when_done);
}

}  // namespace strux::python
