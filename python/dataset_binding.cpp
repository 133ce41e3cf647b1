/// \file dataset_binding.cpp
/// strux.Frame (an RgbdFrame: images as zero-copy arrays) and strux.open_dataset /
/// strux.Dataset (io::OpenDataset: TUM, ICL-NUIM, ScanNet, 7-Scenes, read lazily).
#include <pybind11/stl.h>

#include "io/dataset.hpp"
#include "python/arrays.hpp"
#include "python/results.hpp"

namespace strux::python {
namespace {

using FramePtr = std::shared_ptr<RgbdFrame>;

/// The Python object that keeps `frame` alive, as the base of zero-copy arrays.
py::object FrameOwner(const FramePtr& frame) {
  auto* heap = new FramePtr(frame);
  return py::capsule(heap, [](void* p) { delete static_cast<FramePtr*>(p); });
}

void BindFrame(py::module_& m) {
  py::class_<RgbdFrame, FramePtr>(m, "Frame", "One RGB-D frame: colour, depth, intrinsics, pose.")
      .def(py::init([](const py::object& rgb, const py::object& depth, const py::object& K,
                       const py::object& pose, double depth_scale, double timestamp, size_t index) {
             return std::make_shared<RgbdFrame>(
                 FrameFromArrays(rgb, depth, K, pose, depth_scale, timestamp, index));
           }),
           py::arg("rgb"), py::arg("depth"), py::arg("K"), py::arg("pose") = py::none(),
           py::arg("depth_scale") = 1000.0, py::arg("timestamp") = 0.0, py::arg("index") = 0,
           "A frame from numpy arrays (copied once; checked as Pipeline.process checks them).")
      .def_property_readonly(
          "index", [](const RgbdFrame& f) { return f.index; }, "Index in the sequence.")
      .def_property_readonly(
          "timestamp", [](const RgbdFrame& f) { return f.timestamp; }, "Seconds (dataset clock).")
      .def_property_readonly(
          "rgb",
          [](const FramePtr& f) -> py::object {
            if (f->color.empty()) return py::none();
            return ImageView(f->color, FrameOwner(f));
          },
          "(H, W, 3) uint8 RGB (zero-copy, read-only), or None.")
      .def_property_readonly(
          "depth", [](const FramePtr& f) { return ImageView(f->depth.raw, FrameOwner(f)); },
          "(H, W) uint16 raw depth (zero-copy, read-only); metres = raw / depth_scale; 0 and "
          "65535 = no measurement.")
      .def_property_readonly(
          "depth_scale", [](const RgbdFrame& f) { return f.depth.depth_scale; },
          "Raw depth units per metre.")
      .def(
          "depth_m",
          [](const RgbdFrame& f) {
            py::array_t<float> out({f.depth.height(), f.depth.width()});
            float* dst = out.mutable_data();
            for (size_t i = 0; i < f.depth.raw.data.size(); ++i) dst[i] = f.depth.MetresAt(i);
            return out;
          },
          "Depth in metres as a new (H, W) float32 array (0 = no measurement).")
      .def_property_readonly(
          "K", [](const RgbdFrame& f) { return KFromCamera(f.camera); },
          "3x3 intrinsics of the depth (and colour) image.")
      .def_property_readonly(
          "intrinsics",
          [](const RgbdFrame& f) {
            return py::make_tuple(f.camera.fx, f.camera.fy, f.camera.cx, f.camera.cy);
          },
          "(fx, fy, cx, cy), pixels.")
      .def_property_readonly(
          "pose",
          [](const RgbdFrame& f) -> py::object {
            if (!f.T_world_camera) return py::none();
            return MatrixFromPose(*f.T_world_camera);
          },
          "4x4 camera-to-world matrix (metres), or None.")
      .def_property_readonly(
          "color_name", [](const RgbdFrame& f) { return f.color_name; },
          "File name of the colour image (label images match it), or ''.")
      .def_property_readonly("depth_name", [](const RgbdFrame& f) { return f.depth_name; })
      .def("__repr__", [](const RgbdFrame& f) {
        return "<strux.Frame " + std::to_string(f.index) + ": " + std::to_string(f.depth.width()) +
               "x" + std::to_string(f.depth.height()) + (f.T_world_camera ? ", posed" : "") + ">";
      });
}

/// A dataset with its frames read on demand; shared so that iterators keep it alive.
using DatasetPtr = std::shared_ptr<io::Dataset>;

/// Frame `i` of `d` (negative indices from the end), decoded without the GIL.
FramePtr ReadFrame(const io::Dataset& d, long long i) {
  const long long n = static_cast<long long>(d.size());
  if (i < 0) i += n;
  if (i < 0 || i >= n) {
    throw py::index_error("frame index " + std::to_string(i) + " out of range (" +
                          std::to_string(n) + " frames)");
  }
  py::gil_scoped_release no_gil;
  return std::make_shared<RgbdFrame>(d.Read(static_cast<size_t>(i)));
}

DatasetPtr OpenDataset(const std::string& spec, const std::optional<std::vector<double>>& K,
                       std::optional<double> depth_scale, bool load_color) {
  io::DatasetOptions o;
  if (K) {
    if (K->size() != 4) throw py::value_error("intrinsics: expected (fx, fy, cx, cy)");
    o.intrinsics = Eigen::Vector4d((*K)[0], (*K)[1], (*K)[2], (*K)[3]);
  }
  o.depth_scale = depth_scale;
  o.load_color = load_color;
  return DatasetPtr(io::OpenDataset(spec, o));
}

void BindDatasetClass(py::module_& m) {
  py::class_<io::Dataset, DatasetPtr>(m, "Dataset",
                                      "An RGB-D sequence read lazily; iterate it or index it "
                                      "for strux.Frame objects.")
      .def("__len__", &io::Dataset::size)
      .def("__getitem__", &ReadFrame, py::arg("index"),
           "Decodes frame `index` (raises strux.BadFrameError naming the file for a bad one).")
      .def("__iter__",
           [](const DatasetPtr& d) {
             // A generator over indices: each frame is decoded when it is reached.
             return py::module_::import("builtins")
                 .attr("map")(py::cpp_function([d](long long i) { return ReadFrame(*d, i); }),
                              py::module_::import("builtins").attr("range")(d->size()));
           })
      .def_property_readonly(
          "camera", [](const io::Dataset& d) { return KFromCamera(d.Camera()); },
          "3x3 nominal intrinsics of the depth images.")
      .def_property_readonly(
          "gravity",
          [](const io::Dataset& d) -> py::object {
            const auto g = d.GravityWorld();
            if (!g) return py::none();
            return ArrayFromVector(*g);
          },
          "Unit gravity (3,) in the world frame of the poses, or None (pass it to Pipeline and "
          "Map as gravity=).")
      .def("__repr__", [](const io::Dataset& d) { return "<strux.Dataset " + d.Describe() + ">"; });
}

}  // namespace

void BindDataset(py::module_& m) {
  BindFrame(m);
  BindDatasetClass(m);
  m.def("open_dataset", &OpenDataset, py::arg("spec"), py::arg("intrinsics") = py::none(),
        py::arg("depth_scale") = py::none(), py::arg("load_color") = true,
        "Opens 'tum:DIR', 'icl:DIR', 'scannet:DIR' or '7scenes:DIR' (strux synth writes TUM "
        "folders). intrinsics (fx, fy, cx, cy) and depth_scale override the dataset's. Raises "
        "strux.BadDatasetError naming the folder when it cannot be read.");
}

}  // namespace strux::python
