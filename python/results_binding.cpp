/// \file results_binding.cpp
/// strux.Plane, strux.Component, strux.RejectedPlane, strux.FrameResult and
/// strux.PlaneDetectionResult: read-only views of a FrameRecord (results.hpp).
#include <pybind11/stl.h>

#include "io/components_writer.hpp"
#include "io/jsonl_writer.hpp"
#include "python/arrays.hpp"
#include "python/results.hpp"
#include "strux/pipeline/component_mask.hpp"

namespace strux::python {

const Image<uint16_t>& FrameRecord::ComponentMask() const {
  if (!component_mask_) component_mask_ = pipeline::ComponentMask(result);
  return *component_mask_;
}

const Image<uint16_t>& FrameRecord::PlaneMask() const {
  if (!plane_mask_) {
    // One pseudo-component per plane, so that planes are painted exactly as components are.
    pipeline::FrameResult per_plane;
    per_plane.width = result.width;
    per_plane.height = result.height;
    per_plane.inlier_stride_px = result.inlier_stride_px;
    per_plane.planes = result.planes;
    per_plane.components.resize(result.planes.size());
    for (size_t i = 0; i < result.planes.size(); ++i) {
      per_plane.components[i].plane_indices = {static_cast<int>(i)};
    }
    plane_mask_ = pipeline::ComponentMask(per_plane);
  }
  return *plane_mask_;
}

py::object Owner(const FrameRecordPtr& record) {
  auto* heap = new FrameRecordPtr(record);
  return py::capsule(heap, [](void* p) { delete static_cast<FrameRecordPtr*>(p); });
}

py::array MaskOf(const Image<uint16_t>& raster, uint16_t value) {
  py::array_t<bool> out({raster.height, raster.width});
  bool* dst = out.mutable_data();
  for (size_t i = 0; i < raster.data.size(); ++i) dst[i] = raster.data[i] == value;
  return out;
}

namespace {

py::array PlaneArray(const Plane& p) {
  return ArrayFromVector(Eigen::Vector4d(p.normal.x(), p.normal.y(), p.normal.z(), p.d));
}

/// json.loads of a record written by io/ (the CLI's own JSON, so the two cannot disagree).
py::object JsonToPython(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// Adds `normal`, `d` and `plane` (the camera-frame plane_cam of get(ref)) to `cls`.
template <typename Ref, typename Get>
void AddCameraPlane(py::class_<Ref>& cls, Get get) {
  cls.def_property_readonly(
         "normal", [get](const Ref& r) { return ArrayFromVector(get(r).plane_cam.normal); },
         "Unit normal (3,), camera frame, toward the camera.")
      .def_property_readonly(
          "d", [get](const Ref& r) { return get(r).plane_cam.d; }, "Offset, metres (d > 0).")
      .def_property_readonly(
          "plane", [get](const Ref& r) { return PlaneArray(get(r).plane_cam); },
          "(nx, ny, nz, d), camera frame: n . p + d = 0.");
}

void BindPlane(py::module_& m) {
  using P = PlaneRef;
  auto get = [](const P& r) -> const DetectedPlane& { return r.record->result.planes[r.index]; };
  py::class_<P> cls(m, "Plane",
                    "A geometric plane of stage 1 (camera frame, n . p + d = 0, d > 0).");
  AddCameraPlane(cls, get);
  cls.def_property_readonly(
         "id", [](const P& r) { return r.index; }, "Index in the frame's planes.")
      .def_property_readonly(
          "centroid", [get](const P& r) { return ArrayFromVector(get(r).centroid_cam); },
          "Inlier centroid (3,), camera frame, metres.")
      .def_property_readonly(
          "rmse_m", [get](const P& r) { return get(r).rmse_m; },
          "RMS point-to-plane distance of the inliers, metres.")
      .def_property_readonly(
          "extent_m", [get](const P& r) { return ArrayFromVector(get(r).extent_m); },
          "Major and minor side lengths (2,), metres.")
      .def_property_readonly(
          "inliers", [get](const P& r) { return get(r).inlier_pixels.size(); },
          "Number of inlier pixels (sampled every stride_px pixels).")
      .def_property_readonly(
          "inlier_pixels",
          [get](const P& r) {
            const auto& px = get(r).inlier_pixels;
            return ViewOf(px.data(), {static_cast<py::ssize_t>(px.size())}, Owner(r.record));
          },
          "Row-major pixel indices v * width + u of the inliers (int32, zero-copy, read-only).")
      .def_property_readonly(
          "mask",
          [](const P& r) {
            return MaskOf(r.record->PlaneMask(), static_cast<uint16_t>(r.index + 1));
          },
          "(H, W) bool: the plane's pixels, each inlier filling its stride block.")
      .def("__repr__", [get](const P& r) {
        const auto& p = get(r);
        return "<strux.Plane " + std::to_string(r.index) + ": " +
               std::to_string(p.inlier_pixels.size()) +
               " inliers, d=" + std::to_string(p.plane_cam.d) + " m>";
      });
}

void BindComponent(py::module_& m) {
  using C = ComponentRef;
  auto get = [](const C& r) -> const components::Component& {
    return r.record->result.components[r.index];
  };
  auto world = [get](const C& r) -> std::optional<Plane> { return get(r).plane_world; };
  py::class_<C> cls(m, "Component", "A building component (wall or floor) found in one frame.");
  AddCameraPlane(cls, get);
  cls.def_property_readonly(
         "id", [](const C& r) { return r.index; },
         "Index in the frame; its value in FrameResult.mask is id + 1.")
      .def_property_readonly(
          "label", [get](const C& r) { return ToString(get(r).label); }, "'wall' or 'floor'.")
      .def_property_readonly(
          "centroid", [get](const C& r) { return ArrayFromVector(get(r).centroid_cam); },
          "Inlier centroid (3,), camera frame, metres.")
      .def_property_readonly(
          "plane_world",
          [world](const C& r) -> py::object {
            const auto p = world(r);
            return p ? py::object(PlaneArray(*p)) : py::object(py::none());
          },
          "(nx, ny, nz, d) in the world frame, or None for a frame without a pose.")
      .def_property_readonly(
          "inliers", [get](const C& r) { return get(r).inliers; },
          "Inlier pixels of its geometric plane (as components.jsonl).")
      .def_property_readonly(
          "score", [get](const C& r) { return get(r).score; }, "Fusion score in [0, 1].")
      .def_property_readonly(
          "plane_indices", [get](const C& r) { return get(r).plane_indices; },
          "Indices of the geometric planes (FrameResult.planes) it is made of.")
      .def_property_readonly(
          "mask",
          [](const C& r) {
            return MaskOf(r.record->ComponentMask(), static_cast<uint16_t>(r.index + 1));
          },
          "(H, W) bool: its pixels (the masks/ PNG of `strux detect` == id + 1).")
      .def("__repr__", [get](const C& r) {
        const auto& c = get(r);
        return "<strux.Component " + std::to_string(r.index) + ": " + ToString(c.label) + ", " +
               std::to_string(c.inliers) + " inliers, score " + std::to_string(c.score) + ">";
      });
}

void BindRejected(py::module_& m) {
  using R = RejectedRef;
  auto get = [](const R& r) -> const components::RejectedPlane& {
    return r.record->result.rejected[r.index];
  };
  py::class_<R> cls(m, "RejectedPlane",
                    "A geometric plane that did not become a component, and why.");
  AddCameraPlane(cls, get);
  cls.def_property_readonly(
         "plane_index", [get](const R& r) { return get(r).plane_index; },
         "Index into FrameResult.planes.")
      .def_property_readonly(
          "label", [get](const R& r) { return ToString(get(r).label); },
          "Label it had when rejected ('none', 'other', 'wall', ...).")
      .def_property_readonly(
          "reason", [get](const R& r) { return ToString(get(r).reason); },
          "Why, e.g. 'above_floor', 'no_semantic_match' (docs/formats.md).")
      .def("__repr__", [get](const R& r) {
        return "<strux.RejectedPlane " + ToString(get(r).label) + ": " + ToString(get(r).reason) +
               ">";
      });
}

template <typename Ref>
std::vector<Ref> ElementsOf(const FrameRecordPtr& rec, size_t n) {
  std::vector<Ref> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = Ref{{rec, i}};
  return out;
}

py::dict TimingsOf(const pipeline::StageTimings& t) {
  py::dict d;
  d["detect_ms"] = t.detect_ms;
  d["segment_ms"] = t.segment_ms;
  d["semantic_ms"] = t.semantic_ms;
  d["fusion_ms"] = t.fusion_ms;
  d["validation_ms"] = t.validation_ms;
  d["pipeline_ms"] = t.PipelineMs();
  return d;
}

/// planes.jsonl's record of `rec` (time_ms = the estimator's time).
nlohmann::ordered_json PlanesJson(const FrameRecord& rec) {
  const auto& r = rec.result;
  return io::PlanesRecordJson(io::PlanesRecord{r.frame_index, r.timestamp, r.timings.detect_ms,
                                               &r.planes, r.T_world_camera});
}

void BindFrameResult(py::module_& m) {
  using F = FrameRecord;
  py::class_<F, std::shared_ptr<F>>(m, "FrameResult",
                                    "Everything the pipeline found in one frame: components, "
                                    "rejected planes with their reasons, the geometric planes, "
                                    "up and the per-stage times.")
      .def_property_readonly("frame_index", [](const F& r) { return r.result.frame_index; })
      .def_property_readonly(
          "timestamp", [](const F& r) { return r.result.timestamp; }, "Seconds.")
      .def_property_readonly("width", [](const F& r) { return r.result.width; })
      .def_property_readonly("height", [](const F& r) { return r.result.height; })
      .def_property_readonly(
          "components",
          [](const std::shared_ptr<F>& r) {
            return ElementsOf<ComponentRef>(r, r->result.components.size());
          },
          "Walls and floors (list of Component).")
      .def_property_readonly(
          "rejected",
          [](const std::shared_ptr<F>& r) {
            return ElementsOf<RejectedRef>(r, r->result.rejected.size());
          },
          "Every other geometric plane with its reason (list of RejectedPlane).")
      .def_property_readonly(
          "planes",
          [](const std::shared_ptr<F>& r) {
            return ElementsOf<PlaneRef>(r, r->result.planes.size());
          },
          "Stage 1's geometric planes (list of Plane).")
      .def_property_readonly(
          "mask",
          [](const std::shared_ptr<F>& r) { return ImageView(r->ComponentMask(), Owner(r)); },
          "(H, W) uint16, component id + 1 per pixel, 0 = none (zero-copy, read-only); the same "
          "raster as `strux detect`'s masks/<frame>.png.")
      .def_property_readonly(
          "up_cam", [](const F& r) { return ArrayFromVector(r.result.up_cam); },
          "Unit up (3,) used, camera frame.")
      .def_property_readonly("up_source", [](const F& r) { return ToString(r.result.up_source); })
      .def_property_readonly("floor_height_m", [](const F& r) { return r.result.floor_height_m; })
      .def_property_readonly("has_segmentation",
                             [](const F& r) { return r.result.has_segmentation; })
      .def_property_readonly(
          "pose",
          [](const F& r) -> py::object {
            if (!r.result.T_world_camera) return py::none();
            return MatrixFromPose(*r.result.T_world_camera);
          },
          "4x4 camera-to-world pose, or None.")
      .def_property_readonly(
          "timings", [](const F& r) { return TimingsOf(r.result.timings); },
          "Per-stage wall-clock milliseconds.")
      .def(
          "to_json", [](const F& r) { return JsonToPython(io::ComponentsRecordJson(r.result)); },
          "The record `strux detect` writes to components.jsonl for this frame, as a dict.")
      .def(
          "planes_json", [](const F& r) { return JsonToPython(PlanesJson(r)); },
          "The record `strux detect` writes to planes.jsonl for this frame, as a dict.")
      .def("__repr__", [](const F& r) {
        int walls = 0, floors = 0;
        for (const auto& c : r.result.components) {
          walls += c.label == semantics::SemanticClass::kWall;
          floors += c.label == semantics::SemanticClass::kFloor;
        }
        return "<strux.FrameResult frame " + std::to_string(r.result.frame_index) + ": " +
               std::to_string(walls) + " walls, " + std::to_string(floors) + " floors, " +
               std::to_string(r.result.rejected.size()) + " rejected>";
      });
}

void BindPlaneDetection(py::module_& m) {
  using D = PlaneDetection;
  py::class_<D>(m, "PlaneDetectionResult", "The planes of one depth image (strux.detect_planes).")
      .def_property_readonly(
          "planes",
          [](const D& d) { return ElementsOf<PlaneRef>(d.record, d.record->result.planes.size()); },
          "Planes, largest first (list of Plane).")
      .def_property_readonly(
          "mask", [](const D& d) { return ImageView(d.record->PlaneMask(), Owner(d.record)); },
          "(H, W) uint16, plane id + 1 per pixel, 0 = none (zero-copy, read-only).")
      .def_property_readonly("width", [](const D& d) { return d.record->result.width; })
      .def_property_readonly("height", [](const D& d) { return d.record->result.height; })
      .def_property_readonly(
          "stride_px", [](const D& d) { return d.record->result.inlier_stride_px; },
          "Inliers lie on the grid of every stride_px-th pixel.")
      .def_property_readonly("time_ms",
                             [](const D& d) { return d.record->result.timings.detect_ms; })
      .def(
          "to_json", [](const D& d) { return JsonToPython(PlanesJson(*d.record)); },
          "The planes.jsonl record of these planes, as a dict.")
      .def("__len__", [](const D& d) { return d.record->result.planes.size(); })
      .def("__repr__", [](const D& d) {
        return "<strux.PlaneDetectionResult: " + std::to_string(d.record->result.planes.size()) +
               " planes>";
      });
}

}  // namespace

void BindResults(py::module_& m) {
  BindPlane(m);
  BindComponent(m);
  BindRejected(m);
  BindFrameResult(m);
  BindPlaneDetection(m);
}

}  // namespace strux::python
