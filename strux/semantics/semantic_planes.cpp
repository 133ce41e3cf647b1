#include "strux/semantics/semantic_planes.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>

namespace strux::semantics {
namespace {

/// One usable sample of the grid: a back-projected point of a building-class pixel.
struct Sample {
  Eigen::Vector3f p;
  float weight;     // confidence / sigma(z)^2
  float threshold;  // inlier band, metres
  float confidence;
  uint16_t class_id;
  uint16_t instance;
  uint8_t cls;  // SemanticClass
};

bool IsBuildingClass(SemanticClass c) {
  return c == SemanticClass::kWall || c == SemanticClass::kFloor || c == SemanticClass::kCeiling;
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
    stats.Add(s.p.cast<double>(), s.weight);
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

struct SemanticPlaneExtractor::Scratch {
  std::vector<int> grid;  // sample index per grid cell, -1 none
  std::vector<Sample> samples;
  std::vector<int> segment_of;  // segment per sample
  std::vector<int> seg_start;   // segments as ranges of seg_members
  std::vector<int> seg_members;
  std::vector<int> queue;  // explicit BFS queue
  std::vector<uint8_t> is_in;
  std::vector<int> remaining, rest, eval, inliers;
};

SemanticPlaneExtractor::SemanticPlaneExtractor(const SemanticPlanesConfig& config,
                                               ClassMap class_map)
    : config_(config), class_map_(std::move(class_map)), scratch_(std::make_unique<Scratch>()) {
  config_.Validate();
  class_map_.Validate();
  table_ = class_map_.Table();
}
SemanticPlaneExtractor::~SemanticPlaneExtractor() = default;
SemanticPlaneExtractor::SemanticPlaneExtractor(SemanticPlaneExtractor&&) noexcept = default;
SemanticPlaneExtractor& SemanticPlaneExtractor::operator=(SemanticPlaneExtractor&&) noexcept =
    default;

SemanticPlanesResult SemanticPlaneExtractor::Extract(const LabelMap& labels,
                                                     const DepthImage& depth,
                                                     const PinholeCamera& camera,
                                                     uint64_t seed_salt) {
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
  Scratch& sc = *scratch_;

  // Class filtration (the paper's L_Psi) at full resolution: fusion reads it per inlier.
  result.class_image = Image<uint8_t>(W, H, 1, static_cast<uint8_t>(SemanticClass::kNone));
  const size_t n_pix = static_cast<size_t>(W) * H;
  const int num_classes = class_map_.num_classes;
  const float min_conf = static_cast<float>(config_.min_confidence);
  const uint16_t* lab = labels.labels.data.data();
  const float* conf = has_conf ? labels.confidence.data.data() : nullptr;
  const SemanticClass* table = table_.data();
  uint8_t* cls_img = result.class_image.data.data();
  for (size_t i = 0; i < n_pix; ++i) {
    const int id = lab[i];
    if (id >= num_classes) {
      throw std::invalid_argument("class id " + std::to_string(id) + " at pixel (" +
                                  std::to_string(i % W) + ", " + std::to_string(i / W) +
                                  ") is outside class map '" + class_map_.name + "' (ids 0.." +
                                  std::to_string(num_classes - 1) + ")");
    }
    const bool ok = !conf || conf[i] >= min_conf;
    cls_img[i] = ok ? static_cast<uint8_t>(table[id]) : static_cast<uint8_t>(SemanticClass::kNone);
  }

  // Sample grid of building-class points.
  const int s = config_.stride_px;
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  sc.grid.assign(static_cast<size_t>(gw) * gh, -1);
  sc.samples.clear();
  sc.samples.reserve(sc.grid.size());
  const DepthNoiseModel noise = config_.depth_noise();
  const float k_sig = static_cast<float>(config_.inlier_sigmas);
  const float min_thr = static_cast<float>(config_.min_inlier_threshold_m);
  const float zmin = static_cast<float>(config_.min_depth_m);
  const float zmax = static_cast<float>(config_.max_depth_m);
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  for (int gv = 0; gv < gh; ++gv) {
    const int v = gv * s;
    for (int gu = 0; gu < gw; ++gu) {
      const int u = gu * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const auto c = static_cast<SemanticClass>(cls_img[i]);
      if (!IsBuildingClass(c)) continue;
      const float z = depth.MetresAt(i);
      if (!(z >= zmin && z <= zmax)) continue;
      const float sigma = noise.Sigma(z);
      const float cf = conf ? conf[i] : 1.0f;
      Sample smp;
      smp.p = Eigen::Vector3f((u - cx) * z / fx, (v - cy) * z / fy, z);
      smp.weight = cf / (sigma * sigma);
      smp.threshold = std::max(min_thr, k_sig * sigma);
      smp.confidence = cf;
      smp.class_id = lab[i];
      smp.instance = has_inst ? labels.instances.data[i] : 0;
      smp.cls = static_cast<uint8_t>(c);
      sc.grid[static_cast<size_t>(gv) * gw + gu] = static_cast<int>(sc.samples.size());
      sc.samples.push_back(smp);
    }
  }
  const std::vector<Sample>& samples = sc.samples;
  const size_t ns = samples.size();

  // Segments: instances where given, else 4-connected same-class components (explicit queue),
  // split at depth discontinuities. Each segment is a contiguous range of seg_members.
  sc.segment_of.assign(ns, -1);
  sc.seg_start.clear();
  sc.seg_members.clear();
  sc.seg_members.reserve(ns);
  if (has_inst) {
    std::unordered_map<uint32_t, int> seg_of_key;
    std::vector<int> counts;
    for (size_t k = 0; k < ns; ++k) {
      if (samples[k].instance == 0) continue;
      const uint32_t key = (static_cast<uint32_t>(samples[k].instance) << 8) | samples[k].cls;
      auto [it, inserted] = seg_of_key.emplace(key, static_cast<int>(counts.size()));
      if (inserted) counts.push_back(0);
      ++counts[static_cast<size_t>(it->second)];
      sc.segment_of[k] = it->second;
    }
    // Counting sort of the samples by segment.
    std::vector<int> fill(counts.size() + 1, 0);
    for (size_t g = 0; g < counts.size(); ++g) fill[g + 1] = fill[g] + counts[g];
    sc.seg_start.assign(fill.begin(), fill.end() - 1);
    sc.seg_members.resize(static_cast<size_t>(fill.back()));
    for (size_t k = 0; k < ns; ++k) {
      const int g = sc.segment_of[k];
      if (g >= 0)
        sc.seg_members[static_cast<size_t>(fill[static_cast<size_t>(g)]++)] = static_cast<int>(k);
    }
  }
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  const float jump = static_cast<float>(config_.max_depth_jump_ratio);
  for (int cell = 0; cell < gw * gh; ++cell) {
    const int k0 = sc.grid[static_cast<size_t>(cell)];
    if (k0 < 0 || sc.segment_of[static_cast<size_t>(k0)] >= 0) continue;
    const int seg = static_cast<int>(sc.seg_start.size());
    sc.seg_start.push_back(static_cast<int>(sc.seg_members.size()));
    sc.segment_of[static_cast<size_t>(k0)] = seg;
    sc.queue.clear();
    sc.queue.push_back(cell);
    for (size_t head = 0; head < sc.queue.size(); ++head) {
      const int c = sc.queue[head];
      const int k = sc.grid[static_cast<size_t>(c)];
      sc.seg_members.push_back(k);
      const Sample& sk = samples[static_cast<size_t>(k)];
      const int cu = c % gw, cv = c / gw;
      for (int n = 0; n < 4; ++n) {
        const int nu = cu + du[n], nv = cv + dv[n];
        if (nu < 0 || nv < 0 || nu >= gw || nv >= gh) continue;
        const int nc = nv * gw + nu;
        const int kn = sc.grid[static_cast<size_t>(nc)];
        if (kn < 0 || sc.segment_of[static_cast<size_t>(kn)] >= 0) continue;
        const Sample& sn = samples[static_cast<size_t>(kn)];
        if (sn.cls != sk.cls || sn.instance != 0) continue;
        if (std::abs(sn.p.z() - sk.p.z()) > jump * sk.p.z()) continue;
        sc.segment_of[static_cast<size_t>(kn)] = seg;
        sc.queue.push_back(nc);
      }
    }
  }
  sc.seg_start.push_back(static_cast<int>(sc.seg_members.size()));

  // Weighted RANSAC per segment (the paper's second RANSAC pass on L_Psi).
  sc.is_in.assign(ns, 0);
  const size_t nseg = sc.seg_start.size() - 1;
  for (size_t seg = 0; seg < nseg; ++seg) {
    const int b = sc.seg_start[seg], e = sc.seg_start[seg + 1];
    if (e - b < config_.min_segment_samples) continue;
    std::vector<int>& remaining = sc.remaining;
    remaining.assign(sc.seg_members.begin() + b, sc.seg_members.begin() + e);
    std::mt19937 rng(static_cast<uint32_t>(Mix(config_.seed ^ Mix(seed_salt) ^ Mix(seg + 1))));
    const int seg_size = e - b;
    const Sample& first = samples[static_cast<size_t>(remaining[0])];
    const auto label = static_cast<SemanticClass>(first.cls);
    for (int round = 0; round < config_.max_planes_per_segment; ++round) {
      const int n = static_cast<int>(remaining.size());
      if (n < std::max(config_.min_plane_samples, 3)) break;
      std::uniform_int_distribution<int> pick(0, n - 1);
      std::vector<int>& eval = sc.eval;
      eval.clear();
      if (n <= config_.ransac_eval_samples) {
        eval = remaining;
      } else {
        for (int q = 0; q < config_.ransac_eval_samples; ++q)
          eval.push_back(remaining[static_cast<size_t>(pick(rng))]);
      }
      float best_score = -1.0f;
      Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
      float best_d = 0.0f;
      for (int it = 0; it < config_.ransac_iterations; ++it) {
        const Eigen::Vector3f& a = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        const Eigen::Vector3f& bb = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        const Eigen::Vector3f& c = samples[static_cast<size_t>(remaining[pick(rng)])].p;
        Eigen::Vector3f nrm = (bb - a).cross(c - a);
        const float len = nrm.norm();
        if (len < 1e-6f) continue;
        nrm /= len;
        const float d = -nrm.dot(a);
        float score = 0.0f;
        for (const int q : eval) {
          const Sample& smp = samples[static_cast<size_t>(q)];
          if (std::abs(nrm.dot(smp.p) + d) <= smp.threshold) score += smp.weight;
        }
        if (score > best_score) {
          best_score = score;
          best_n = nrm;
          best_d = d;
        }
      }
      if (best_score <= 0.0f) break;
      // Inliers of the best hypothesis, weighted refit, one more inlier pass with the refit.
      std::vector<int>& inliers = sc.inliers;
      std::optional<WeightedFit> wf;
      for (int pass = 0; pass < 2; ++pass) {
        inliers.clear();
        for (const int k : remaining) {
          const Sample& smp = samples[static_cast<size_t>(k)];
          if (std::abs(best_n.dot(smp.p) + best_d) <= smp.threshold) inliers.push_back(k);
        }
        if (static_cast<int>(inliers.size()) < config_.min_plane_samples) break;
        wf = FitWeighted(samples, inliers);
        if (!wf) break;
        best_n = wf->fit.plane.normal.cast<float>();
        best_d = static_cast<float>(wf->fit.plane.d);
      }
      if (!wf || static_cast<int>(inliers.size()) < config_.min_plane_samples) break;
      SemanticPlane sp;
      sp.label = label;
      sp.class_id = first.class_id;
      sp.instance_id = first.instance;
      sp.plane_cam = wf->fit.plane;
      sp.centroid_cam = wf->fit.centroid;
      sp.normal_std_deg = wf->normal_std_deg;
      sp.offset_std_m = wf->offset_std_m;
      sp.segment_samples = seg_size;
      sp.inlier_samples = static_cast<int>(inliers.size());
      sp.mean_confidence = wf->mean_confidence;
      result.planes.push_back(sp);
      // Remove the inliers and look for another plane in the rest of the segment.
      for (const int k : inliers) sc.is_in[static_cast<size_t>(k)] = 1;
      sc.rest.clear();
      for (const int k : remaining)
        if (!sc.is_in[static_cast<size_t>(k)]) sc.rest.push_back(k);
      for (const int k : inliers) sc.is_in[static_cast<size_t>(k)] = 0;
      remaining.swap(sc.rest);
    }
  }
  return result;
}

}  // namespace strux::semantics
