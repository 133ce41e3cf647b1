#include "io/components_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "io/errors.hpp"
#include "io/image_io.hpp"
#include "io/png_encode.hpp"

namespace strux::io {
namespace {

nlohmann::ordered_json Vec3(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

}  // namespace

nlohmann::ordered_json ComponentsRecordJson(const pipeline::FrameResult& r) {
  nlohmann::ordered_json j;
  j["frame"] = r.frame_index;
  j["timestamp"] = r.timestamp;
  j["time_ms"] = r.timings.PipelineMs();
  j["segment_ms"] = r.timings.segment_ms;
  j["stage_ms"] = {{"detect", r.timings.detect_ms},
                   {"semantic", r.timings.semantic_ms},
                   {"fusion", r.timings.fusion_ms},
                   {"validation", r.timings.validation_ms}};
  j["up_cam"] = Vec3(r.up_cam);
  j["up_source"] = ToString(r.up_source);
  auto comps = nlohmann::ordered_json::array();
  for (size_t i = 0; i < r.components.size(); ++i) {
    const auto& c = r.components[i];
    nlohmann::ordered_json jc;
    jc["id"] = i;
    jc["label"] = ToString(c.label);
    jc["normal"] = Vec3(c.plane_cam.normal);
    jc["d"] = c.plane_cam.d;
    jc["centroid"] = Vec3(c.centroid_cam);
    if (c.plane_world) {
      jc["normal_world"] = Vec3(c.plane_world->normal);
      jc["d_world"] = c.plane_world->d;
    }
    jc["inliers"] = c.inliers;
    jc["score"] = c.score;
    comps.push_back(std::move(jc));
  }
  j["components"] = std::move(comps);
  auto rej = nlohmann::ordered_json::array();
  for (const auto& rp : r.rejected) {
    nlohmann::ordered_json jr;
    jr["normal"] = Vec3(rp.plane_cam.normal);
    jr["d"] = rp.plane_cam.d;
    jr["label"] = ToString(rp.label);
    jr["reason"] = ToString(rp.reason);
    rej.push_back(std::move(jr));
  }
  j["rejected"] = std::move(rej);
  return j;
}

std::string ComponentMaskPath(const std::string& out_dir, size_t frame_index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", frame_index);
  return (std::filesystem::path(out_dir) / "masks" / name).string();
}

void WriteComponentMask(const std::string& path, const Image<uint16_t>& mask) {
  // libpng, not cv::imwrite (io/png_encode.hpp); WritePng creates the masks/ folder.
  PngLayout layout;
  layout.width = mask.width;
  layout.height = mask.height;
  layout.bit_depth = 16;
  WritePng(path, mask.data.data(), layout);
}

Image<uint16_t> ReadComponentMask(const std::string& path) {
  GrayImage m = ReadGrayImage(path, "component mask");
  if (m.bit_depth != 16) {
    throw BadFrameError(
        path, "component mask must be 16-bit grey, got " + std::to_string(m.bit_depth) + "-bit");
  }
  return std::move(m.values);
}

}  // namespace strux::io
