#include "strux/semantics/semantic_planes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

#include "strux/geometry/plane_refit.hpp"
#include "strux/semantics/semantic_planes_steps.hpp"

namespace strux::semantics {
namespace steps {
namespace {

bool IsBuildingClass(SemanticClass c) {
  return c == SemanticClass::kWall || c == SemanticClass::kFloor || c == SemanticClass::kCeiling;
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void CheckLabelMapSize(const LabelMap& labels, int width, int height) {
  if (labels.labels.width != width || labels.labels.height != height)
    throw std::invalid_argument("label map is " +
                                SizeText(labels.labels.width, labels.labels.height) +
                                " but the depth image is " + SizeText(width, height));
  const auto& conf = labels.confidence;
  if (!conf.empty() && (conf.width != width || conf.height != height))
    throw std::invalid_argument("confidence map size differs from the label map");
  const auto& inst = labels.instances;
  if (!inst.empty() && (inst.width != width || inst.height != height))
    throw std::invalid_argument("instance map size differs from the label map");
}

Image<uint8_t> FilterClasses(const LabelMap& labels, const ClassMap& class_map,
                             double min_confidence) {
  const int W = labels.labels.width, H = labels.labels.height;
  Image<uint8_t> out(W, H, 1, static_cast<uint8_t>(SemanticClass::kNone));
  const std::vector<SemanticClass> table = class_map.Table();
  const int num_classes = class_map.num_classes;
  const float min_conf = static_cast<float>(min_confidence);
  const uint16_t* lab = labels.labels.data.data();
  const float* conf = labels.confidence.empty() ? nullptr : labels.confidence.data.data();
  const size_t n_pix = static_cast<size_t>(W) * H;
  for (size_t i = 0; i < n_pix; ++i) {
    const int id = lab[i];
    if (id >= num_classes) {
      throw std::invalid_argument("class id " + std::to_string(id) + " at pixel (" +
                                  std::to_string(i % W) + ", " + std::to_string(i / W) +
                                  ") is outside class map '" + class_map.name + "' (ids 0.." +
                                  std::to_string(num_classes - 1) + ")");
    }
    if (!conf || conf[i] >= min_conf) out.data[i] = static_cast<uint8_t>(table[id]);
  }
  return out;
}

SampleGrid SampleLabelledPoints(const Image<uint8_t>& class_image, const LabelMap& labels,
                                const DepthImage& depth, const PinholeCamera& camera,
                                const SemanticPlanesConfig& config, const SensorConfig& sensor,
                                SampleGrid grid) {
  const int W = class_image.width, H = class_image.height;
  const int s = camera.PixelsForAngle(config.sample_angle_deg);
  grid.stride_px = s;
  grid.cols = (W + s - 1) / s;
  grid.rows = (H + s - 1) / s;
  grid.cell.assign(static_cast<size_t>(grid.cols) * grid.rows, -1);
  grid.samples.clear();
  const DepthNoiseModel& noise = sensor.depth_noise;
  const float k_sig = static_cast<float>(config.inlier_sigmas);
  const float min_thr = static_cast<float>(config.min_inlier_threshold_m);
  const float zmin = static_cast<float>(sensor.min_depth_m);
  const float zmax = static_cast<float>(sensor.max_depth_m);
  const float fx = static_cast<float>(camera.fx), fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx), cy = static_cast<float>(camera.cy);
  const float* conf = labels.confidence.empty() ? nullptr : labels.confidence.data.data();
  const bool has_inst = !labels.instances.empty();
  for (int gv = 0; gv < grid.rows; ++gv) {
    const int v = gv * s;
    for (int gu = 0; gu < grid.cols; ++gu) {
      const int u = gu * s;
      const size_t i = static_cast<size_t>(v) * W + u;
      const auto c = static_cast<SemanticClass>(class_image.data[i]);
      if (!IsBuildingClass(c)) continue;
      const float z = depth.MetresAt(i);
      if (!(z >= zmin && z <= zmax)) continue;
      const float sigma = noise.Sigma(z);
      Sample smp;
      smp.confidence = conf ? conf[i] : 1.0f;
      smp.p = Eigen::Vector3f((u - cx) * z / fx, (v - cy) * z / fy, z);
      smp.weight = smp.confidence / (sigma * sigma);
      smp.threshold = std::max(min_thr, k_sig * sigma);
      smp.class_id = labels.labels.data[i];
      smp.instance = has_inst ? labels.instances.data[i] : 0;
      smp.cls = c;
      grid.cell[static_cast<size_t>(gv) * grid.cols + gu] = static_cast<int>(grid.samples.size());
      grid.samples.push_back(smp);
    }
  }
  return grid;
}

namespace {

/// Instance segments: samples with an instance id grouped by (instance, class) into
/// `segment_of`, appended to `seg` as ranges (counting sort by segment).
void GroupInstances(const std::vector<Sample>& samples, std::vector<int>& segment_of,
                    Segments& seg) {
  std::unordered_map<uint32_t, int> seg_of_key;
  std::vector<int> counts;
  for (size_t k = 0; k < samples.size(); ++k) {
    if (samples[k].instance == 0) continue;
    const uint32_t key =
        (static_cast<uint32_t>(samples[k].instance) << 8) | static_cast<uint32_t>(samples[k].cls);
    auto [it, inserted] = seg_of_key.emplace(key, static_cast<int>(counts.size()));
    if (inserted) counts.push_back(0);
    ++counts[static_cast<size_t>(it->second)];
    segment_of[k] = it->second;
  }
  std::vector<int> fill(counts.size() + 1, 0);
  for (size_t g = 0; g < counts.size(); ++g) fill[g + 1] = fill[g] + counts[g];
  seg.start.assign(fill.begin(), fill.end() - 1);
  seg.members.resize(static_cast<size_t>(fill.back()));
  for (size_t k = 0; k < samples.size(); ++k) {
    const int g = segment_of[k];
    if (g >= 0)
      seg.members[static_cast<size_t>(fill[static_cast<size_t>(g)]++)] = static_cast<int>(k);
  }
}

/// Grows the 4-connected same-class segment of grid cell `cell0` (breadth first over `queue`)
/// among the samples without instance, appending its samples to `seg.members`.
void GrowSegment(const SampleGrid& grid, int cell0, int id, float jump,
                 std::vector<int>& segment_of, std::vector<int>& queue, Segments& seg) {
  static constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};
  const auto& samples = grid.samples;
  segment_of[static_cast<size_t>(grid.cell[static_cast<size_t>(cell0)])] = id;
  queue.clear();
  queue.push_back(cell0);
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    const int k = grid.cell[static_cast<size_t>(c)];
    seg.members.push_back(k);
    const Sample& sk = samples[static_cast<size_t>(k)];
    const int cu = c % grid.cols, cv = c / grid.cols;
    for (int n = 0; n < 4; ++n) {
      const int nu = cu + kDu[n], nv = cv + kDv[n];
      if (nu < 0 || nv < 0 || nu >= grid.cols || nv >= grid.rows) continue;
      const int nc = nv * grid.cols + nu;
      const int kn = grid.cell[static_cast<size_t>(nc)];
      if (kn < 0 || segment_of[static_cast<size_t>(kn)] >= 0) continue;
      const Sample& sn = samples[static_cast<size_t>(kn)];
      if (sn.cls != sk.cls || sn.instance != 0) continue;
      if (std::abs(sn.p.z() - sk.p.z()) > jump * sk.p.z()) continue;  // occlusion edge
      segment_of[static_cast<size_t>(kn)] = id;
      queue.push_back(nc);
    }
  }
}

}  // namespace

Segments SplitSegments(const SampleGrid& grid, double max_depth_jump_ratio, Segments seg) {
  const size_t ns = grid.samples.size();
  std::vector<int> segment_of(ns, -1);
  seg.start.clear();
  seg.members.clear();
  seg.members.reserve(ns);
  GroupInstances(grid.samples, segment_of, seg);
  std::vector<int> queue;
  const float jump = static_cast<float>(max_depth_jump_ratio);
  for (size_t cell = 0; cell < grid.cell.size(); ++cell) {
    const int k0 = grid.cell[cell];
    if (k0 < 0 || segment_of[static_cast<size_t>(k0)] >= 0) continue;
    const int id = static_cast<int>(seg.start.size());
    seg.start.push_back(static_cast<int>(seg.members.size()));
    GrowSegment(grid, static_cast<int>(cell), id, jump, segment_of, queue, seg);
  }
  seg.start.push_back(static_cast<int>(seg.members.size()));
  return seg;
}

uint64_t SegmentSeed(uint32_t config_seed, uint64_t seed_salt, size_t segment) {
  return Hash64(config_seed ^ Hash64(seed_salt) ^ Hash64(static_cast<uint64_t>(segment) + 1));
}

std::optional<Plane> WeightedRansac(const std::vector<Sample>& samples,
                                    const std::vector<int>& points,
                                    const SemanticPlanesConfig& config, Rng& rng) {
  const auto n = static_cast<uint32_t>(points.size());
  if (n < 3) return std::nullopt;
  auto pick = [&]() -> const Sample& { return samples[static_cast<size_t>(points[rng.Below(n)])]; };
  // Hypotheses are scored on a random subset (with replacement) of a large segment.
  std::vector<int> eval_subset;
  if (n > static_cast<uint32_t>(config.ransac_eval_samples)) {
    eval_subset.reserve(static_cast<size_t>(config.ransac_eval_samples));
    for (int q = 0; q < config.ransac_eval_samples; ++q)
      eval_subset.push_back(points[rng.Below(n)]);
  }
  const std::vector<int>& eval = eval_subset.empty() ? points : eval_subset;
  float best_score = -1.0f;
  Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
  float best_d = 0.0f;
  for (int it = 0; it < config.ransac_iterations; ++it) {
    const Eigen::Vector3f& a = pick().p;
    const Eigen::Vector3f& b = pick().p;
    const Eigen::Vector3f& c = pick().p;
    Eigen::Vector3f nrm = (b - a).cross(c - a);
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
  if (!(best_score > 0.0f)) return std::nullopt;
  return Plane{best_n.cast<double>(), static_cast<double>(best_d)};
}

std::optional<SegmentFit> RefitSegmentPlane(const std::vector<Sample>& samples,
                                            const std::vector<int>& points, const Plane& hypothesis,
                                            const SemanticPlanesConfig& config,
                                            const SensorConfig& sensor) {
  SegmentFit out;
  PlaneStats all;  // unweighted: its centroid is the origin of the refit's sums
  for (const int k : points) all.Add(samples[static_cast<size_t>(k)].p.cast<double>());
  if (!(all.count > 0.0)) return std::nullopt;
  // The inlier band is the cut of every pass, so RefitPass's own sigma cut is switched off.
  const RefitOptions options{1, std::numeric_limits<double>::infinity()};
  bool too_few = false;
  out.plane = RefitWeighted(hypothesis, all.sum / all.count, sensor.depth_noise, options,
                            [&](const RefitPass& pass, CentredPlaneStats& sums) {
                              out.inliers.clear();
                              for (const int k : points) {
                                const Sample& s = samples[static_cast<size_t>(k)];
                                const Eigen::Vector3d p = s.p.cast<double>();
                                if (std::abs(pass.plane.SignedDistance(p)) <= s.threshold)
                                  out.inliers.push_back(k);
                              }
                              too_few =
                                  static_cast<int>(out.inliers.size()) < config.min_plane_samples;
                              if (too_few)
                                return;  // no sums: the refit stops, and so does this segment
                              for (const int k : out.inliers) {
                                const Sample& s = samples[static_cast<size_t>(k)];
                                const Eigen::Vector3d p = s.p.cast<double>();
                                sums.Add(p, s.confidence * pass.Weight(p));
                              }
                            });
  if (too_few) return std::nullopt;
  return out;
}

SemanticPlane MakeSemanticPlane(const std::vector<Sample>& samples, const SegmentFit& fit,
                                const Sample& first, int segment_samples) {
  CentredPlaneStats sums;
  sums.origin = samples[static_cast<size_t>(fit.inliers.front())].p.cast<double>();
  double sum_w2 = 0.0, sum_conf = 0.0;
  for (const int k : fit.inliers) {
    const Sample& s = samples[static_cast<size_t>(k)];
    sums.Add(s.p.cast<double>(), s.weight);
    sum_w2 += static_cast<double>(s.weight) * s.weight;
    sum_conf += s.confidence;
  }
  const PlaneStats& st = sums.stats;
  const Eigen::Vector3d mean = st.sum / st.count;  // relative to the origin
  const Eigen::Matrix3d cov = st.sum_outer / st.count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d lambda = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector3d centroid = mean + sums.origin;
  // Covariance of a weighted plane fit: residual variance s^2 = lambda_0, effective sample count
  // N_eff = (sum w)^2 / sum w^2 (Kish); the normal tilts toward eigenvector i with variance
  // s^2 / (N_eff lambda_i), and d = -n . c picks up the centroid lever arm.
  const double n_eff = st.count * st.count / std::max(sum_w2, 1e-300);
  const double s2 = lambda(0);
  const double var1 = s2 / (n_eff * std::max(lambda(1), 1e-12));
  const double var2 = s2 / (n_eff * std::max(lambda(2), 1e-12));
  const double lever1 = es.eigenvectors().col(1).dot(centroid);
  const double lever2 = es.eigenvectors().col(2).dot(centroid);
  SemanticPlane sp;
  sp.label = first.cls;
  sp.class_id = first.class_id;
  sp.instance_id = first.instance;
  sp.plane_cam = fit.plane;
  sp.centroid_cam = centroid;
  sp.normal_std_deg = std::sqrt(var1 + var2) * 180.0 / M_PI;
  sp.offset_std_m = std::sqrt(s2 / n_eff + var1 * lever1 * lever1 + var2 * lever2 * lever2);
  sp.segment_samples = segment_samples;
  sp.inlier_samples = static_cast<int>(fit.inliers.size());
  sp.mean_confidence = sum_conf / static_cast<double>(fit.inliers.size());
  return sp;
}

std::vector<int> RemoveInliers(const std::vector<int>& points, const std::vector<int>& inliers) {
  std::vector<int> rest;
  rest.reserve(points.size() - std::min(points.size(), inliers.size()));
  size_t j = 0;
  for (const int k : points) {
    if (j < inliers.size() && inliers[j] == k) {
      ++j;
      continue;
    }
    rest.push_back(k);
  }
  return rest;
}

std::vector<SemanticPlane> SegmentPlanes(const std::vector<Sample>& samples,
                                         const std::vector<int>& members,
                                         const SemanticPlanesConfig& config,
                                         const SensorConfig& sensor, Rng& rng) {
  std::vector<SemanticPlane> planes;
  const int segment_samples = static_cast<int>(members.size());
  if (segment_samples < config.min_segment_samples) return planes;
  const Sample& first = samples[static_cast<size_t>(members.front())];
  std::vector<int> remaining = members;
  for (int round = 0; round < config.max_planes_per_segment; ++round) {
    if (static_cast<int>(remaining.size()) < std::max(config.min_plane_samples, 3)) break;
    const auto hypothesis = WeightedRansac(samples, remaining, config, rng);
    if (!hypothesis) break;
    const auto fit = RefitSegmentPlane(samples, remaining, *hypothesis, config, sensor);
    if (!fit) break;
    planes.push_back(MakeSemanticPlane(samples, *fit, first, segment_samples));
    // Another plane in the rest of the segment (two walls of a corner).
    remaining = RemoveInliers(remaining, fit->inliers);
  }
  return planes;
}

}  // namespace steps

struct SemanticPlaneExtractor::Scratch {
  steps::SampleGrid grid;
  steps::Segments segments;
};

SemanticPlaneExtractor::SemanticPlaneExtractor(const SemanticPlanesConfig& config,
                                               ClassMap class_map, const SensorConfig& sensor)
    : config_(config),
      class_map_(std::move(class_map)),
      sensor_(sensor),
      scratch_(std::make_unique<Scratch>()) {
  config_.Validate();
  class_map_.Validate();
  sensor_.Validate();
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
  steps::CheckLabelMapSize(labels, depth.width(), depth.height());
  result.has_segmentation = true;
  Scratch& sc = *scratch_;
  // L_Psi: class filtration at full resolution (fusion reads it per inlier).
  result.class_image = steps::FilterClasses(labels, class_map_, config_.min_confidence);
  // The labelled points with depth, on the angular sample grid.
  sc.grid = steps::SampleLabelledPoints(result.class_image, labels, depth, camera, config_, sensor_,
                                        std::move(sc.grid));
  // Segments: instances, else connected regions of one class split at depth jumps.
  sc.segments = steps::SplitSegments(sc.grid, config_.max_depth_jump_ratio, std::move(sc.segments));
  // Per segment: weighted RANSAC, refit, labelled plane (the planes Pi_Psi).
  for (size_t g = 0; g < sc.segments.size(); ++g) {
    if (sc.segments.Size(g) < config_.min_segment_samples) continue;
    Rng rng(steps::SegmentSeed(config_.seed, seed_salt, g));
    const auto planes =
        steps::SegmentPlanes(sc.grid.samples, sc.segments.Members(g), config_, sensor_, rng);
    result.planes.insert(result.planes.end(), planes.begin(), planes.end());
  }
  return result;
}

}  // namespace strux::semantics
