#include "io/jsonl_writer.hpp"

#include <filesystem>
#include <system_error>

namespace strux::io {
namespace fs = std::filesystem;

JsonlWriter::JsonlWriter(const std::string& dir, const std::string& name) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir, "cannot create output folder" + (ec ? ": " + ec.message() : ""));
  }
  final_path_ = (fs::path(dir) / name).string();
  partial_path_ = final_path_ + ".partial";
  fs::remove(final_path_, ec);
  if (ec) throw InputError(final_path_, "cannot remove old output: " + ec.message());
  out_.open(partial_path_, std::ios::out | std::ios::trunc);
  if (!out_) throw InputError(partial_path_, "cannot open for writing");
}

JsonlWriter::~JsonlWriter() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(partial_path_, ec);  // Never throw from a destructor; best effort.
}

void JsonlWriter::Write(const nlohmann::ordered_json& record) {
  if (committed_) throw InputError(final_path_, "write after commit");
  out_ << record.dump() << '\n';
  if (!out_) throw InputError(partial_path_, "write failed (disk full?)");
  ++lines_;
}

std::string JsonlWriter::Commit() {
  if (committed_) return final_path_;
  out_.flush();
  if (!out_) throw InputError(partial_path_, "write failed (disk full?)");
  out_.close();
  std::error_code ec;
  fs::rename(partial_path_, final_path_, ec);
  if (ec) throw InputError(final_path_, "cannot rename " + partial_path_ + ": " + ec.message());
  committed_ = true;
  return final_path_;
}

namespace {
nlohmann::ordered_json Vec(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}
}  // namespace

nlohmann::ordered_json PlanesRecordJson(const PlanesRecord& record) {
  nlohmann::ordered_json j;
  j["frame"] = record.frame;
  j["timestamp"] = record.timestamp;
  j["time_ms"] = record.time_ms;
  nlohmann::ordered_json planes = nlohmann::ordered_json::array();
  if (record.planes != nullptr) {
    for (const DetectedPlane& p : *record.planes) {
      nlohmann::ordered_json jp;
      jp["id"] = p.id;
      jp["normal"] = Vec(p.plane_cam.normal);
      jp["d"] = p.plane_cam.d;
      jp["inliers"] = p.inlier_pixels.size();
      jp["centroid"] = Vec(p.centroid_cam);
      jp["rmse_m"] = p.rmse_m;
      if (record.T_world_camera) {
        const Plane plane_world = p.plane_cam.Transformed(*record.T_world_camera);
        jp["normal_world"] = Vec(plane_world.normal);
        jp["d_world"] = plane_world.d;
      }
      planes.push_back(std::move(jp));
    }
  }
  j["planes"] = std::move(planes);
  return j;
}

}  // namespace strux::io
