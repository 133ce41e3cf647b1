/// \file overlay.cpp
/// RenderOverlay, the contact sheet and the sink that writes them. Everything is drawn on a BGR
/// cv::Mat and converted to RGB at the end.
#include "io/overlay.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/errors.hpp"
#include "io/png_encode.hpp"
#include "io/scene_graph_io.hpp"
#include "strux/pipeline/component_mask.hpp"
#include "strux/scene_graph/scene_graph.hpp"

namespace strux::io {
namespace {

namespace fs = std::filesystem;

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.55;  // about 12 px capitals: legible at 100 %
constexpr int kTextThickness = 1;
const cv::Scalar kRejectBgr(200, 60, 230);  // magenta: no class colour is near it
const cv::Scalar kBoxBgr(30, 30, 30), kWhite(255, 255, 255);

cv::Scalar Bgr(scene_graph::Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Mat ToBgr(const ColorImage& rgb) {
  cv::Mat bgr;
  const cv::Mat view(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data()));
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

ColorImage ToRgb(const cv::Mat& bgr) {
  ColorImage out(bgr.cols, bgr.rows, 3);
  cv::Mat dst(bgr.rows, bgr.cols, CV_8UC3, out.data.data());
  cv::cvtColor(bgr, dst, cv::COLOR_BGR2RGB);
  return out;
}

/// The frame's colour at the result's size, or its depth as grey (near bright) when it has none.
cv::Mat Background(const RgbdFrame& frame, int width, int height) {
  cv::Mat bgr;
  if (!frame.color.empty() && frame.color.channels == 3) {
    bgr = ToBgr(frame.color);
  } else {
    bgr = cv::Mat(frame.depth.height(), frame.depth.width(), CV_8UC3, cv::Scalar(90, 90, 90));
    for (int v = 0; v < bgr.rows; ++v)
      for (int u = 0; u < bgr.cols; ++u) {
        const float m = frame.depth.MetresAt(static_cast<size_t>(v) * bgr.cols + u);
        const auto g = static_cast<uint8_t>(m > 0 ? std::clamp(255.0 - 30.0 * m, 40.0, 255.0) : 0);
        bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
      }
  }
  if (bgr.empty()) return cv::Mat(height, width, CV_8UC3, cv::Scalar(90, 90, 90));
  if (bgr.cols != width || bgr.rows != height) cv::resize(bgr, bgr, cv::Size(width, height));
  return bgr;
}

/// Text on a dark box; `org` is the top-left corner of the box.
void BoxedText(cv::Mat& img, const std::string& text, cv::Point org, cv::Scalar fg,
               double scale = kTextScale) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, scale, kTextThickness, &baseline);
  const int pad = 3;
  const cv::Rect box(org.x, org.y, sz.width + 2 * pad, sz.height + baseline + 2 * pad);
  cv::rectangle(img, box & cv::Rect(0, 0, img.cols, img.rows), kBoxBgr, cv::FILLED);
  cv::putText(img, text, {org.x + pad, org.y + pad + sz.height}, kFont, scale, fg, kTextThickness,
              cv::LINE_AA);
}

/// Boxed text centred on `centre` (or moved up or down by up to three box heights), kept
/// inside the image, where its box overlaps none of `placed`: labels never cover each other or
/// the legend. When no position is free it is drawn at `centre` anyway unless `may_skip`.
/// Returns whether it was drawn.
bool CentredLabel(cv::Mat& img, const std::string& text, cv::Point centre, cv::Scalar fg,
                  std::vector<cv::Rect>& placed, bool may_skip) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, kTextScale, kTextThickness, &baseline);
  const int w = sz.width + 6, h = sz.height + baseline + 6;
  auto box_at = [&](int dy) {
    return cv::Rect(std::clamp(centre.x - w / 2, 0, std::max(0, img.cols - w)),
                    std::clamp(centre.y - h / 2 + dy, 0, std::max(0, img.rows - h)), w, h);
  };
  auto free = [&](const cv::Rect& box) {
    return std::none_of(placed.begin(), placed.end(),
                        [&](const cv::Rect& r) { return (r & box).area() > 0; });
  };
  std::optional<cv::Rect> chosen;
  for (const int k : {0, 1, -1, 2, -2, 3, -3}) {
    if (free(box_at(k * h))) {
      chosen = box_at(k * h);
      break;
    }
  }
  if (!chosen && may_skip) return false;
  // Crowded: over other labels if need be, but never over the legend (placed.front()).
  for (const int k : {0, 1, -1, 2, -2, 3, -3}) {
    if (chosen || placed.empty()) break;
    if ((placed.front() & box_at(k * h)).area() == 0) chosen = box_at(k * h);
  }
  const cv::Rect box = chosen.value_or(box_at(0));
  BoxedText(img, text, box.tl(), fg);
  placed.push_back(box);
  return true;
}

/// A point of `mask` (8-bit, non-zero inside; not empty) about farthest from its border: inside
/// even for a non-convex shape. The distance transform runs on the mask's bounding box at a
/// quarter of the resolution (a label needs a point well inside, not the exact one; at full
/// resolution it would cost more than the rest of the overlay).
cv::Point InteriorPoint(const cv::Mat& mask) {
  constexpr int kStep = 4;
  const cv::Rect box = cv::boundingRect(mask);
  cv::Mat small, padded, dist;
  cv::resize(mask(box), small,
             cv::Size(std::max(1, box.width / kStep), std::max(1, box.height / kStep)), 0, 0,
             cv::INTER_NEAREST);
  cv::copyMakeBorder(small, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::distanceTransform(padded, dist, cv::DIST_L2, 3);
  cv::Point best;
  cv::minMaxLoc(dist, nullptr, nullptr, nullptr, &best);
  return {box.x + static_cast<int>((best.x - 0.5) * box.width / small.cols),
          box.y + static_cast<int>((best.y - 0.5) * box.height / small.rows)};
}

/// The stride x stride blocks of `pixels` (row-major indices at the result's size) as a mask.
cv::Mat PixelMask(const std::vector<int32_t>& pixels, const pipeline::FrameResult& r) {
  cv::Mat mask(r.height, r.width, CV_8UC1, cv::Scalar(0));
  const int s = std::max(1, r.inlier_stride_px);
  for (const int32_t p : pixels) {
    if (p < 0 || p >= r.width * r.height) continue;
    cv::rectangle(mask, cv::Rect(p % r.width, p / r.width, s, s), 255, cv::FILLED);
  }
  return mask;
}

void Outline(cv::Mat& img, const cv::Mat& mask, cv::Scalar color, int thickness) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(img, contours, -1, color, thickness, cv::LINE_AA);
}

/// Blends each component's pixels with its class colour and outlines it; returns the masks.
std::vector<cv::Mat> FillComponents(cv::Mat& img, const pipeline::FrameResult& r, double alpha) {
  const Image<uint16_t> ids = pipeline::ComponentMask(r);
  const cv::Mat id_mat(r.height, r.width, CV_16UC1, const_cast<uint16_t*>(ids.data.data()));
  std::vector<cv::Mat> masks;
  for (size_t i = 0; i < r.components.size(); ++i) {
    masks.push_back(id_mat == static_cast<uint16_t>(i + 1));
    if (cv::countNonZero(masks.back()) == 0) continue;
    const cv::Scalar c = Bgr(scene_graph::ClassColor(r.components[i].label));
    const cv::Rect box = cv::boundingRect(masks.back());  // blend only there
    cv::Mat roi = img(box), tinted;
    cv::addWeighted(roi, 1.0 - alpha, cv::Mat(box.size(), img.type(), c), alpha, 0.0, tinted);
    tinted.copyTo(roi, masks.back()(box));
    Outline(img, masks.back(), c * 0.6, 2);
  }
  return masks;
}

/// "<id> <label>" on each component (always drawn: the id is what the user looks up).
void LabelComponents(cv::Mat& img, const pipeline::FrameResult& r,
                     const std::vector<cv::Mat>& masks, std::vector<cv::Rect>& placed) {
  for (size_t i = 0; i < r.components.size(); ++i) {
    if (cv::countNonZero(masks[i]) == 0) continue;
    const auto rgb = scene_graph::ClassColor(r.components[i].label);
    CentredLabel(img, std::to_string(i) + " " + ToString(r.components[i].label),
                 InteriorPoint(masks[i]), Bgr(rgb) * 0.5 + kWhite * 0.5, placed, false);
  }
}

/// The reason of a rejection as short text ("free top", "no semantic match").
std::string ShortReason(components::RejectReason reason) {
  std::string s = ToString(reason);
  for (const char* prefix : {"wall_", "floor_"})
    if (s.rfind(prefix, 0) == 0 && s != "wall_not_vertical" && s != "floor_not_horizontal")
      s = s.substr(std::string(prefix).size());
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

/// The inlier masks of the rejected planes (empty for a bad index), outlined in magenta.
std::vector<cv::Mat> OutlineRejected(cv::Mat& img, const pipeline::FrameResult& r) {
  std::vector<cv::Mat> masks;
  for (const auto& rej : r.rejected) {
    const bool ok = rej.plane_index >= 0 && static_cast<size_t>(rej.plane_index) < r.planes.size();
    masks.push_back(ok ? PixelMask(r.planes[static_cast<size_t>(rej.plane_index)].inlier_pixels, r)
                       : cv::Mat());
    if (!masks.back().empty()) Outline(img, masks.back(), kRejectBgr, 2);
  }
  return masks;
}

/// The reasons of the rejected planes, largest first, where they do not cover another label.
void LabelRejected(cv::Mat& img, const pipeline::FrameResult& r, const std::vector<cv::Mat>& masks,
                   std::vector<cv::Rect>& placed) {
  std::vector<std::pair<int, size_t>> by_size;
  for (size_t k = 0; k < masks.size(); ++k)
    if (!masks[k].empty()) by_size.emplace_back(cv::countNonZero(masks[k]), k);
  std::sort(by_size.rbegin(), by_size.rend());
  for (const auto& [pixels, k] : by_size) {
    if (pixels == 0) continue;
    CentredLabel(img, ShortReason(r.rejected[k].reason), InteriorPoint(masks[k]),
                 kRejectBgr * 0.4 + kWhite * 0.6, placed, true);
  }
}

/// The legend box at the top left; returns its rectangle.
cv::Rect DrawLegend(cv::Mat& img, const pipeline::FrameResult& r) {
  size_t walls = 0, floors = 0;
  for (const auto& c : r.components) {
    walls += c.label == semantics::SemanticClass::kWall;
    floors += c.label == semantics::SemanticClass::kFloor;
  }
  const std::string rows[] = {"frame " + std::to_string(r.frame_index),
                              "wall (" + std::to_string(walls) + ")",
                              "floor (" + std::to_string(floors) + ")",
                              "rejected plane (" + std::to_string(r.rejected.size()) + ")"};
  const int row_h = 22, x0 = 6, y0 = 6, width = 200;
  const cv::Rect box(x0, y0, width, 4 * row_h + 6);
  cv::rectangle(img, box, kBoxBgr, cv::FILLED);
  const cv::Scalar swatch[] = {
      kBoxBgr, Bgr(scene_graph::ClassColor(semantics::SemanticClass::kWall)),
      Bgr(scene_graph::ClassColor(semantics::SemanticClass::kFloor)), kRejectBgr};
  for (int k = 0; k < 4; ++k) {
    const int y = y0 + 4 + k * row_h;
    if (k == 1 || k == 2)
      cv::rectangle(img, cv::Rect(x0 + 6, y + 3, 16, 14), swatch[k], cv::FILLED);
    if (k == 3) cv::rectangle(img, cv::Rect(x0 + 6, y + 3, 16, 14), swatch[k], 2);
    cv::putText(img, rows[k], {x0 + (k == 0 ? 6 : 30), y + 16}, kFont, kTextScale, kWhite,
                kTextThickness, cv::LINE_AA);
  }
  return box;
}

}  // namespace

ColorImage RenderOverlay(const RgbdFrame& frame, const pipeline::FrameResult& result,
                         const OverlayConfig& config) {
  config.Validate();
  if (result.width <= 0 || result.height <= 0)
    throw std::invalid_argument("RenderOverlay: the result has no image size");
  cv::Mat img = Background(frame, result.width, result.height);
  const std::vector<cv::Mat> rejected = OutlineRejected(img, result);
  const std::vector<cv::Mat> components = FillComponents(img, result, config.fill_alpha);
  std::vector<cv::Rect> placed{DrawLegend(img, result)};
  LabelComponents(img, result, components, placed);
  LabelRejected(img, result, rejected, placed);
  return ToRgb(img);
}

std::vector<size_t> ContactSample(const std::vector<size_t>& selected, size_t count) {
  if (selected.size() <= count) return selected;
  std::vector<size_t> out;
  for (size_t k = 0; k < count; ++k) {
    const size_t i = count == 1 ? 0 : k * (selected.size() - 1) / (count - 1);
    if (out.empty() || out.back() != selected[i]) out.push_back(selected[i]);
  }
  return out;
}

ColorImage ContactSheet(const std::vector<std::pair<size_t, ColorImage>>& thumbnails,
                        const std::string& title, const OverlayConfig& config) {
  config.Validate();
  if (thumbnails.empty()) throw std::invalid_argument("ContactSheet: no thumbnails");
  const int tw = config.thumbnail_width_px;
  int th = 0;  // the tallest scaled thumbnail sets the row height
  for (const auto& [frame, img] : thumbnails)
    th = std::max(th,
                  static_cast<int>(std::lround(static_cast<double>(img.height) * tw / img.width)));
  const int cols = std::min<int>(config.contact_columns, static_cast<int>(thumbnails.size()));
  const int rows = (static_cast<int>(thumbnails.size()) + cols - 1) / cols;
  const int gap = 8, caption_h = 26, title_h = 36;
  cv::Mat sheet(title_h + rows * (th + caption_h + gap) + gap, gap + cols * (tw + gap), CV_8UC3,
                cv::Scalar(245, 245, 245));
  cv::putText(sheet, title, {gap, 25}, kFont, 0.7, cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  for (size_t k = 0; k < thumbnails.size(); ++k) {
    const int x = gap + static_cast<int>(k % cols) * (tw + gap);
    const int y = title_h + static_cast<int>(k / cols) * (th + caption_h + gap);
    const cv::Mat bgr = ToBgr(thumbnails[k].second);
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(tw, std::max(1, bgr.rows * tw / bgr.cols)), 0, 0,
               cv::INTER_AREA);
    small.copyTo(sheet(cv::Rect(x, y, small.cols, small.rows)));
    cv::putText(sheet, "frame " + std::to_string(thumbnails[k].first), {x, y + th + 19}, kFont,
                kTextScale, cv::Scalar(20, 20, 20), kTextThickness, cv::LINE_AA);
  }
  return ToRgb(sheet);
}

std::string OverlayPath(const std::string& out_dir, size_t frame_index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.png", frame_index);
  return (fs::path(out_dir) / "overlay" / name).string();
}

OverlaySink::OverlaySink(std::string out_dir, bool write_overlays,
                         std::vector<size_t> contact_frames, OverlayConfig config)
    : out_dir_(std::move(out_dir)),
      write_overlays_(write_overlays),
      contact_frames_(std::move(contact_frames)),
      config_(config) {
  config_.Validate();
  std::sort(contact_frames_.begin(), contact_frames_.end());
  if (write_overlays_) {
    const fs::path dir = fs::path(out_dir_) / "overlay";
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError(dir.string(), "cannot create folder: " + ec.message());
  }
}

void OverlaySink::OnResult(const RgbdFrame& frame, const pipeline::FrameResult& result) {
  const bool sampled =
      std::binary_search(contact_frames_.begin(), contact_frames_.end(), result.frame_index);
  if (!write_overlays_ && !sampled) return;
  const ColorImage overlay = RenderOverlay(frame, result, config_);
  if (write_overlays_) {
    io::WritePng(OverlayPath(out_dir_, result.frame_index), ToBgr(overlay));
    ++overlays_written_;
  }
  if (!sampled) return;
  // Keep only the thumbnail (a quarter of the pixels of VGA at the default width).
  const cv::Mat bgr = ToBgr(overlay);
  cv::Mat small;
  const int tw = config_.thumbnail_width_px;
  cv::resize(bgr, small, cv::Size(tw, std::max(1, bgr.rows * tw / bgr.cols)), 0, 0, cv::INTER_AREA);
  thumbnails_.emplace_back(result.frame_index, ToRgb(small));
}

std::optional<std::string> OverlaySink::WriteContactSheet(const std::string& title) const {
  if (thumbnails_.empty()) return std::nullopt;
  const std::string path = (fs::path(out_dir_) / "contact.png").string();
  io::WritePng(path, ToBgr(ContactSheet(thumbnails_, title, config_)));
  return path;
}

}  // namespace strux::io
