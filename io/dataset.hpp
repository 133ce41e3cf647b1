#pragma once
/// \file dataset.hpp
/// Lazy RGB-D dataset readers. A dataset is opened from a spec "KIND:DIR" with KIND one of
/// tum, icl, scannet, 7scenes. Frames are decoded on demand by Read(i); nothing is preloaded.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "io/errors.hpp"
#include "strux/geometry/frame.hpp"

namespace strux::io {

/// Overrides and options for opening a dataset.
struct DatasetOptions {
  std::optional<Eigen::Vector4d> intrinsics;  ///< fx, fy, cx, cy override, pixels.
  std::optional<double> depth_scale;          ///< Raw depth units per metre override.
  double max_time_diff_s = 0.02;              ///< TUM colour/depth association tolerance, s.
  bool load_color = true;                     ///< Decode colour images (false: depth only).
  bool check_depth = true;  ///< Reject frames without valid depth or with an implausible scale.
  bool tum_mocap_gravity = true;  ///< tum: TUM RGB-D Freiburg 1/2/3 sequences posed by their
                                  ///< groundtruth.txt (motion-capture frame, z up) and without
                                  ///< gravity.txt get gravity (0, 0, -1) (see dataset.cpp).
  /// Largest depth or colour image accepted, width * height pixels; checked from the header
  /// before decoding (a frame over it is a bad frame).
  int64_t max_image_pixels = int64_t{8192} * 8192;
  /// Receives warnings found while opening (an empty or folder-typed groundtruth.txt); empty:
  /// they are printed to stderr as "strux: warning: ...".
  std::function<void(const std::string&)> warn;
};

/// A sequence of RGB-D frames, read lazily.
class Dataset {
 public:
  virtual ~Dataset() = default;
  /// Number of frames in the sequence.
  virtual size_t size() const = 0;
  /// Decodes frame `index` (0-based, < size()). Throws BadFrameError naming the file and problem
  /// for a missing, corrupt or mis-sized image or a non-finite pose.
  virtual RgbdFrame Read(size_t index) const = 0;
  /// Nominal intrinsics of the depth images.
  virtual PinholeCamera Camera() const = 0;
  /// Unit gravity direction in the world frame of the poses, when the dataset defines one
  /// (gravity.txt, gravity-direction.txt, ScanNet's z-up frame, TUM RGB-D's motion-capture
  /// frame). It holds for posed frames only: a frame without a pose has no world frame.
  virtual std::optional<Eigen::Vector3d> GravityWorld() const { return std::nullopt; }
  /// Human-readable description, e.g. "tum:/data/fr1_desk (573 frames)".
  virtual std::string Describe() const = 0;
};

/// Opens "tum:DIR", "icl:DIR", "scannet:DIR" or "7scenes:DIR". Throws BadDatasetError when the
/// spec or folder is unusable (unknown kind, missing folder, no frames, unreadable index files).
std::unique_ptr<Dataset> OpenDataset(const std::string& spec, const DatasetOptions& options = {});

}  // namespace strux::io
