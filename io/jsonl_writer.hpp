#pragma once
/// \file jsonl_writer.hpp
/// JSON-lines output (one JSON object per line) written atomically: records go to
/// `NAME.partial` and the file is renamed to NAME only by Commit(), so a run that fails or is
/// killed never leaves a half-written file under the final name.

#include <Eigen/Geometry>
#include <cstddef>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "strux/geometry/plane.hpp"

namespace strux::io {

/// Writes `DIR/NAME.partial` line by line; Commit() renames it to `DIR/NAME`.
/// Destroying an uncommitted writer removes the partial file.
class JsonlWriter {
 public:
  /// Creates `dir` if needed and opens `dir/name.partial`. A stale `dir/name` from an earlier
  /// run is removed so that it cannot be mistaken for this run's output. Throws InputError
  /// naming the file when it cannot be created.
  JsonlWriter(const std::string& dir, const std::string& name);
  ~JsonlWriter();
  JsonlWriter(const JsonlWriter&) = delete;
  JsonlWriter& operator=(const JsonlWriter&) = delete;

  /// Appends `record` as one line (compact JSON). Throws InputError when the write fails.
  void Write(const nlohmann::ordered_json& record);
  /// Flushes, closes and renames the partial file to its final name; returns the final path.
  /// Throws InputError when that fails. No Write() after Commit().
  std::string Commit();

  size_t lines() const { return lines_; }                            ///< Records written so far.
  const std::string& final_path() const { return final_path_; }      ///< DIR/NAME.
  const std::string& partial_path() const { return partial_path_; }  ///< DIR/NAME.partial.

 private:
  std::string final_path_;
  std::string partial_path_;
  std::ofstream out_;
  size_t lines_ = 0;
  bool committed_ = false;
};

/// The planes of one frame, as written to planes.jsonl.
struct PlanesRecord {
  size_t frame = 0;        ///< Index of the frame in the sequence.
  double timestamp = 0.0;  ///< Seconds (dataset clock).
  double time_ms = 0.0;    ///< Estimator time for this frame, milliseconds.
  const std::vector<DetectedPlane>* planes = nullptr;  ///< Camera-frame planes (not owned).
  std::optional<Eigen::Isometry3d> T_world_camera;     ///< When known: adds world planes.
};

/// The planes.jsonl record: {"frame", "timestamp", "time_ms", "planes": [{"id", "normal", "d",
/// "inliers", "centroid", "rmse_m"[, "normal_world", "d_world"]}]}. Camera-frame geometry in
/// metres; "inliers" is the inlier pixel count; the world fields (plane transformed by
/// T_world_camera) appear only when the frame has a pose.
nlohmann::ordered_json PlanesRecordJson(const PlanesRecord& record);

}  // namespace strux::io
