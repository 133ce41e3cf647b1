#pragma once
/// \file frame_eval.hpp
/// Frame-level detection metrics of building components against strux synth ground truth
/// (paper, "Building Component Recognition Accuracy", Table III).
///
/// A detection matches a visible ground-truth component when the labels are equal, the normals
/// are within angle_tol_deg, the camera-frame offsets within offset_tol_m, and the detection's
/// mask covers at least min_coverage of the component's visible pixels. Each component is
/// credited to at most one detection (highest coverage first); one detection may be credited
/// with several coplanar components (the wall either side of a door). A detection that matches
/// only components already credited to other detections is a duplicate: a false positive (also
/// when it matches a don't-care component too; the rule below does not excuse duplicates).
///
/// "Don't care" components (as the ignore regions of detection benchmarks): components with
/// fewer than max(min_visible_pixels, min_visible_fraction x image pixels) visible pixels, and
/// facets of curved walls (scene.json "curved": a curved wall is not a planar component). They
/// are not evaluated (no TP, no FN); a detection that is credited with no evaluated component
/// is ignored (neither TP nor FP) when it matches a don't-care component by the rule above, or
/// when at least dont_care_mask_fraction of its mask pixels lie on curved facets (the planar
/// model does not apply there, so neither does the plane test).

#include <stdexcept>
#include <string>
#include <vector>

#include "strux/geometry/image.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::eval {

/// Matching tolerances.
struct FrameEvalConfig {
  double angle_tol_deg = 10.0;         ///< Max normal angle, degrees.
  double offset_tol_m = 0.10;          ///< Max |d_det - d_gt| (camera frame), metres.
  double min_coverage = 0.30;          ///< Min fraction of the component's visible pixels covered.
  int min_visible_pixels = 1000;       ///< Smaller components are "don't care".
  double min_visible_fraction = 0.01;  ///< So are components below this fraction of the image.
  double dont_care_mask_fraction = 0.5;  ///< A detection this much on curved facets is ignored.

  void Validate() const {
    if (!(angle_tol_deg > 0.0 && offset_tol_m > 0.0 && min_coverage >= 0.0 && min_coverage <= 1.0 &&
          min_visible_pixels >= 0 && min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0 &&
          dont_care_mask_fraction > 0.0 && dont_care_mask_fraction <= 1.0))
      throw std::invalid_argument(
          "FrameEvalConfig: tolerances must be > 0, coverage and fractions in [0, 1]");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("angle_tol_deg", self.angle_tol_deg);
    v("offset_tol_m", self.offset_tol_m);
    v("min_coverage", self.min_coverage);
    v("min_visible_pixels", self.min_visible_pixels);
    v("min_visible_fraction", self.min_visible_fraction);
    v("dont_care_mask_fraction", self.dont_care_mask_fraction);
  }
};

/// A ground-truth component seen in the frame.
struct GtView {
  int component_id = -1;  ///< Value in the component image.
  std::string label;      ///< "wall" | "floor".
  Plane plane_cam;        ///< Canonical camera-frame plane.
  int pixels = 0;         ///< Visible pixels.
  bool curved = false;    ///< Facet of a curved wall: "don't care".
};

/// A detected component of the frame.
struct DetectionView {
  std::string label;  ///< "wall" | "floor".
  Plane plane_cam;    ///< Canonical camera-frame plane.
  int mask_id = 0;    ///< Its value in the detection mask (component index + 1).
};

/// Counts of one frame (or summed over frames).
struct Counts {
  long tp = 0;       ///< Ground-truth components found.
  long fn = 0;       ///< Ground-truth components missed.
  long tp_det = 0;   ///< Detections credited with at least one component.
  long fp = 0;       ///< Detections credited with none (incl. duplicates).
  long ignored = 0;  ///< Detections matching only "don't care" components.
  long visible = 0;  ///< Visible (evaluated) ground-truth components.
  Counts& operator+=(const Counts& o) {
    tp += o.tp, fn += o.fn, tp_det += o.tp_det, fp += o.fp, ignored += o.ignored;
    visible += o.visible;
    return *this;
  }
  /// tp_det / (tp_det + fp); 1 when nothing was detected and nothing was there, else 0.
  double Precision() const {
    return tp_det + fp > 0 ? static_cast<double>(tp_det) / (tp_det + fp) : (tp + fn == 0 ? 1 : 0);
  }
  /// tp / (tp + fn); 1 when there was nothing to find.
  double Recall() const { return tp + fn > 0 ? static_cast<double>(tp) / (tp + fn) : 1.0; }
  /// Harmonic mean of precision and recall.
  double F1() const {
    const double p = Precision(), r = Recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

/// Matches one frame. `gt_components` holds the component id per pixel (-1 = none) and
/// `detection_mask` the detection mask id per pixel (0 = none); both of the same size (else
/// std::invalid_argument). `gt` lists every visible wall/floor component (any size, curved
/// facets included).
Counts EvaluateFrame(const std::vector<GtView>& gt, const Image<int>& gt_components,
                     const std::vector<DetectionView>& detections,
                     const Image<uint16_t>& detection_mask, const FrameEvalConfig& config);

}  // namespace strux::eval
