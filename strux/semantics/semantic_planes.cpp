#include "strux/semantics/semantic_planes.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>

namespace strux::semantics {
namespace {

/// One usable sample of the grid: a back-projected point of a building-class pixel.
struct Sample {
  Eigen::Vector3d p;
  double weight;     // confidence / sigma(z)^2
  double threshold;  // inlier band, metres
  float confidence;
  uint16_t class_id;
};

bool IsBuildingClass(SemanticClass c) {
  return c == SemanticClass::kWall || c == SemanticClass::kFloor ||
         c == SemanticClass::kCeiling;
}

uint64_t Mix(uint64_t x) {  // splitmix64 finaliser: decorrelates seeds
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Weighted least-squares plane of the given samples plus the fit uncertainty.
struct WeightedFit {
  PlaneFit fit;
  double normal_std_deg = 0.0;
  double offset_std_m = 0.0;
  double mean_confidence = 0.0;
};

std::optional<WeightedFit> FitWeighted(const std::vector<Sample>& samples,
                                       const std::vector<int>& idx) {
  PlaneStats stats;
  double sum_w2 = 0.0, sum_conf = 0.0;
  for (const int i : idx) {
    const Sample& s = samples[static_cast<size_t>(i)];
    stats.Add(s.p, s.weight);
    sum_w2 += s.weight * s.weight;
    sum_conf += s.confidence;
  }
  if (idx.size() < 3 || !(stats.count > 0.0)) return std::nullopt;
  // PlaneStats::Fit needs count >= 3; weights are arbitrary scale, so normalise to the count.
  const double scale = static_cast<double>(idx.size()) / stats.count;
  PlaneStats norm = stats;
  norm.count *= scale;
  norm.sum *= scale;
  norm.sum_outer *= scale;
  auto fit = norm.Fit();
  if (!fit) return std::nullopt;
  WeightedFit out;
  out.fit = *fit;
  // Covariance of a weighted plane fit: residual variance s^2 = lambda_0, effective sample count
  // N_eff = (sum w)^2 / sum w^2 (Kish); the normal tilts toward eigenvector i with variance
  // s^2 / (N_eff lambda_i), and d = -n . c picks up the centroid lever arm.
  const double n_eff = stats.count * stats.count / std::max(sum_w2, 1e-300);
  const double s2 = fit->eigenvalues(0);
  const double var1 = s2 / (n_eff * std::max(fit->eigenvalues(1), 1e-12));
  const double var2 = s2 / (n_eff * std::max(fit->eigenvalues(2), 1e-12));
  out.normal_std_deg = std::sqrt(var1 + var2) * 180.0 / M_PI;
  const Eigen::Vector3d e1 = fit->eigenvectors.col(1), e2 = fit->eigenvectors.col(2);
  const double lever1 = e1.dot(fit->centroid), lever2 = e2.dot(fit->centroid);
  out.offset_std_m = std::sqrt(s2 / n_eff + var1 * lever1 * lever1 + var2 * lever2 * lever2);
  out.mean_confidence = sum_conf / static_cast<double>(idx.size());
  return out;
}

}  // namespace

SemanticPlaneExtractor::SemanticPlaneExtractor(const SemanticPlanesConfig& config,
                                               ClassMap class_map)
    : config_(config), class_map_(std::move(class_map)) {
  config_.Validate();
  class_map_.Validate();
  table_ = class_map_.Table();
}

SemanticPlanesResult SemanticPlaneExtractor::Extract(const LabelMap& labels,
                                                     const DepthImage& depth,
                                                     const PinholeCamera& camera,
                                                     uint64_t seed_salt) const {
  SemanticPlanesResult result;
  if (labels.empty()) return result;
  const int W = depth.width(), H = depth.height();
  if (labels.labels.width != W || labels.labels.height != H) {
    throw std::invalid_argument("label map is " + std::to_string(labels.labels.width) + "x" +
                                std::to_string(labels.labels.height) + " but the depth image is " +
                                std::to_string(W) + "x" + std::to_string(H));
  }
  const bool has_conf = !labels.confidence.empty();
  if (has_conf && (labels.confidence.width != W || labels.confidence.height != H))
    throw std::invalid_argument("confidence map size differs from the label map");
  const bool has_inst = !labels.instances.empty();
  if (has_inst && (labels.instances.width != W || labels.instances.height != H))
    throw std::invalid_argument("instance map size differs from the label map");
  result.has_segmentation = true;

  // Class filtration (the paper's L_Psi) at full resolution: fusion reads it per inlier.
  result.class_image = Image<uint8_t>(W, H, 1, static_cast<uint8_t>(SemanticClass::kNone));
  const size_t n_pix = static_cast<size_t>(W) * H;
  const int num_classes = class_map_.num_classes;
  const float min_conf = static_cast<float>(config_.min_confidence);
  for (size_t i = 0; i < n_pix; ++i) {
    const int id = labels.labels.data[i];
    if (id >= num_classes) {
      throw std::invalid_argument("class id " + std::to_string(id) + " at pixel (" +
                                  std::to_string(i % W) + ", " + std::to_string(i / W) +
                                  ") is outside class map '" + class_map_.name + "' (ids 0.." +
                                  std::to_string(num_classes - 1) + ")");
    }
    if (has_conf && labels.confidence.data[i] < min_conf) continue;
    result.class_image.data[i] = static_cast<uint8_t>(table_[static_cast<size_t>(id)]);
  }

  // Sample grid of building-class points.
  const int s = config_.stride_px;
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  std::vector<int> grid(static_cast<size_t>(gw) * gh, -1);  // sample index per grid cell
  std::vector<Sample> samples;
  std::vector<uint8_t> sample_class;
  std::vector<uint16_t> sample_inst;
  samples.reserve(grid.size() / 2);
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const int u = gu * s, v = gv * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const auto c = static_cast<SemanticClass>(result.class_image.data[i]);
      if (!IsBuildingClass(c)) continue;
      const double z = depth.MetresAt(i);
      if (!(z >= config_.min_depth_m && z <= config_.max_depth_m)) continue;
      const double dz = z - config_.noise_z0_m;
      const double sigma = config_.noise_sigma0_m + config_.noise_quadratic_per_m * dz * dz;
      const float conf = has_conf ? labels.confidence.data[i] : 1.0f;
      Sample smp{camera.Backproject(u, v, z), conf / (sigma * sigma),
                 std::max(config_.min_inlier_threshold_m, config_.inlier_sigmas * sigma), conf,
                 labels.labels.data[i]};
      grid[static_cast<size_t>(gv) * gw + gu] = static_cast<int>(samples.size());
      samples.push_back(smp);
      sample_class.push_back(static_cast<uint8_t>(c));
      sample_inst.push_back(has_inst ? labels.instances.data[i] : 0);
    }
  }

  // Segments: instances where given, else 4-connected same-class components (explicit queue),
  // split at depth discontinuities.
  std::vector<int> segment_of(samples.size(), -1);
  std::vector<std::vector<int>> segments;
  std::unordered_map<uint32_t, int> instance_segment;
  for (size_t k = 0; k < samples.size(); ++k) {
    if (sample_inst[k] == 0) continue;
    const uint32_t key = (static_cast<uint32_t>(sample_inst[k]) << 8) | sample_class[k];
    auto [it, inserted] = instance_segment.emplace(key, static_cast<int>(segments.size()));
    if (inserted) segments.emplace_back();
    segment_of[k] = it->second;
    segments[static_cast<size_t>(it->second)].push_back(static_cast<int>(k));
  }
  std::deque<int> queue;
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int cell = 0; cell < gw * gh; ++cell) {
    const int k0 = grid[static_cast<size_t>(cell)];
    if (k0 < 0 || segment_of[static_cast<size_t>(k0)] >= 0) continue;
    const int seg = static_cast<int>(segments.size());
    segments.emplace_back();
    segment_of[static_cast<size_t>(k0)] = seg;
    queue.push_back(cell);
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int k = grid[static_cast<size_t>(c)];
      segments[static_cast<size_t>(seg)].push_back(k);
      const int cu = c % gw, cv = c / gw;
      for (int n = 0; n < 4; ++n) {
        const int nu = cu + du[n], nv = cv + dv[n];
        if (nu < 0 || nv < 0 || nu >= gw || nv >= gh) continue;
        const int nc = nv * gw + nu;
        const int kn = grid[static_cast<size_t>(nc)];
        if (kn < 0 || segment_of[static_cast<size_t>(kn)] >= 0) continue;
        if (sample_class[static_cast<size_t>(kn)] != sample_class[static_cast<size_t>(k)]) continue;
        if (sample_inst[static_cast<size_t>(kn)] != 0) continue;
        const double z = samples[static_cast<size_t>(k)].p.z();
        if (std::abs(samples[static_cast<size_t>(kn)].p.z() - z) > config_.max_depth_jump_ratio * z)
          continue;
        segment_of[static_cast<size_t>(kn)] = seg;
        queue.push_back(nc);
      }
    }
  }

  // Weighted RANSAC per segment (the paper's second RANSAC pass on L_Psi).
  for (size_t seg = 0; seg < segments.size(); ++seg) {
    std::vector<int> remaining = segments[seg];
    if (static_cast<int>(remaining.size()) < config_.min_segment_samples) continue;
    std::mt19937_64 rng(Mix(config_.seed ^ Mix(seed_salt) ^ Mix(seg + 1)));
    const int seg_size = static_cast<int>(remaining.size());
    const auto label = static_cast<SemanticClass>(sample_class[static_cast<size_t>(remaining[0])]);
    const int inst = sample_inst[static_cast<size_t>(remaining[0])];
    const int class_id = samples[static_cast<size_t>(remaining[0])].class_id;
    for (int round = 0; round < config_.max_planes_per_segment; ++round) {
      const int n = static_cast<int>(remaining.size());
      if (n < std::max(config_.min_plane_samples, 3)) break;
      std::uniform_int_distribution<int> pick(0, n - 1);
      std::vector<int> eval;
      if (n <= config_.ransac_eval_samples) {
        eval = remaining;
      } else {
        eval.reserve(static_cast<size_t>(config_.ransac_eval_samples));
        for (int e = 0; e < config_.ransac_eval_samples; ++e)
          eval.push_back(remaining[static_cast<size_t>(pick(rng))]);
      }
      double best_score = -1.0;
      Plane best;
      for (int it = 0; it < config_.ransac_iterations; ++it) {
        const Eigen::Vector3d& a = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        const Eigen::Vector3d& b = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        const Eigen::Vector3d& c = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        const Eigen::Vector3d nrm = (b - a).cross(c - a);
        if (nrm.norm() < 1e-9) continue;
        const Plane h = Plane::FromPointNormal(a, nrm);
        double score = 0.0;
        for (const int e : eval) {
          const Sample& smp = samples[static_cast<size_t>(e)];
          if (std::abs(h.SignedDistance(smp.p)) <= smp.threshold) score += smp.weight;
        }
        if (score > best_score) {
          best_score = score;
          best = h;
        }
      }
      if (best_score <= 0.0) break;
      // Inliers of the best hypothesis, weighted refit, one more inlier pass with the refit.
      std::vector<int> inliers;
      std::optional<WeightedFit> wf;
      for (int pass = 0; pass < 2; ++pass) {
        inliers.clear();
        for (const int k : remaining) {
          const Sample& smp = samples[static_cast<size_t>(k)];
          if (std::abs(best.SignedDistance(smp.p)) <= smp.threshold) inliers.push_back(k);
        }
        if (static_cast<int>(inliers.size()) < config_.min_plane_samples) break;
        wf = FitWeighted(samples, inliers);
        if (!wf) break;
        best = wf->fit.plane;
      }
      if (!wf || static_cast<int>(inliers.size()) < config_.min_plane_samples) break;
      SemanticPlane sp;
      sp.label = label;
      sp.class_id = class_id;
      sp.instance_id = inst;
      sp.plane_cam = wf->fit.plane;
      sp.centroid_cam = wf->fit.centroid;
      sp.normal_std_deg = wf->normal_std_deg;
      sp.offset_std_m = wf->offset_std_m;
      sp.segment_samples = seg_size;
      sp.inlier_samples = static_cast<int>(inliers.size());
      sp.mean_confidence = wf->mean_confidence;
      result.planes.push_back(sp);
      // Remove the inliers and look for a second plane in the rest of the segment.
      std::vector<uint8_t> is_in(samples.size(), 0);
      for (const int k : inliers) is_in[static_cast<size_t>(k)] = 1;
      std::vector<int> rest;
      for (const int k : remaining)
        if (!is_in[static_cast<size_t>(k)]) rest.push_back(k);
      remaining.swap(rest);
    }
  }
  return result;
}

}  // namespace strux::semantics
