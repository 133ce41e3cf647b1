#pragma once
/// \file fusion.hpp
/// Stage 3 of the paper (Geometric-Semantic Fusion): associates geometric planes Pi with
/// semantic planes Pi_Psi. A pair scores by normal angle, offset difference and pixel overlap;
/// a pair above the threshold validates the geometric plane and gives it the label. The
/// assignment is one-to-one, greedy by decreasing support (score x geometric inliers, so a wall
/// wins its semantic plane over a small coplanar fragment of it); with accept_fragments,
/// geometric planes left over may then match an already assigned semantic plane (pieces of one
/// surface).

#include <stdexcept>
#include <vector>

#include "strux/components/component.hpp"
#include "strux/geometry/plane.hpp"
#include "strux/semantics/semantic_planes.hpp"

namespace strux::components {

/// Configuration of Fuse().
struct FusionConfig {
  double max_angle_deg = 15.0;      ///< Gate on the normal angle (plus uncertainty), degrees.
  double max_offset_m = 0.15;       ///< Gate on |d_geo - d_sem| (plus uncertainty), metres.
  double uncertainty_sigmas = 3.0;  ///< Gates widen by this many std of the semantic plane.
  double min_overlap = 0.3;         ///< Least fraction of geometric inliers with the label.
  double angle_scale_deg = 10.0;    ///< Angle at which the angle factor is exp(-1/2).
  double offset_scale_m = 0.10;     ///< Offset at which the offset factor is exp(-1/2).
  double min_score = 0.25;          ///< Least score (overlap x angle x offset factors) to match.
  int max_overlap_samples = 4000;   ///< Inliers sampled per plane to measure the overlap (a
                                    ///< cost bound: the overlap is a fraction, so the gates
                                    ///< do not depend on the resolution).
  bool accept_fragments = false;    ///< Also validate further geometric pieces that match an
                                    ///< already assigned semantic plane (one-to-many).

  void Validate() const {
    if (!(max_angle_deg > 0.0 && max_angle_deg < 90.0))
      throw std::invalid_argument("FusionConfig: max_angle_deg must be in (0, 90)");
    if (!(max_offset_m > 0.0 && uncertainty_sigmas >= 0.0 && angle_scale_deg > 0.0 &&
          offset_scale_m > 0.0))
      throw std::invalid_argument("FusionConfig: offsets and scales must be > 0");
    if (!(min_overlap >= 0.0 && min_overlap <= 1.0 && min_score >= 0.0 && min_score <= 1.0))
      throw std::invalid_argument("FusionConfig: min_overlap and min_score must be in [0, 1]");
    if (max_overlap_samples < 1)
      throw std::invalid_argument("FusionConfig: max_overlap_samples must be >= 1");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("max_angle_deg", self.max_angle_deg);
    v("max_offset_m", self.max_offset_m);
    v("uncertainty_sigmas", self.uncertainty_sigmas);
    v("min_overlap", self.min_overlap);
    v("angle_scale_deg", self.angle_scale_deg);
    v("offset_scale_m", self.offset_scale_m);
    v("min_score", self.min_score);
    v("max_overlap_samples", self.max_overlap_samples);
    v("accept_fragments", self.accept_fragments);
  }
};

/// One scored (geometric, semantic) pair.
struct FusionMatch {
  int plane_index = -1;     ///< Geometric plane.
  int semantic_index = -1;  ///< Semantic plane.
  double score = 0.0;       ///< overlap * exp(-a^2/2sa^2) * exp(-o^2/2so^2), in [0, 1].
  double overlap = 0.0;     ///< Fraction of the geometric inliers carrying the semantic label.
  double angle_deg = 0.0;   ///< Angle between the normals.
  double offset_m = 0.0;    ///< |d_geo - d_sem|.
};

/// Output of Fuse().
struct FusionResult {
  std::vector<Candidate> validated;     ///< Validated geometric planes with their label.
  std::vector<RejectedPlane> rejected;  ///< Planes without a match (kNoSemanticMatch).
  std::vector<FusionMatch> matches;     ///< The accepted pairs (one per validated plane).
};

/// Fuses geometric planes with semantic planes. `semantic.class_image` gives the per-pixel label
/// for the overlap; it must be of size width x height (the depth image the inlier indices refer
/// to), else std::invalid_argument. Preconditions: config validated by the caller (Validate()).
FusionResult Fuse(const std::vector<DetectedPlane>& planes,
                  const semantics::SemanticPlanesResult& semantic, int width, int height,
                  const FusionConfig& config);

}  // namespace strux::components
