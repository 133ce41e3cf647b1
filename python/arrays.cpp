/// \file arrays.cpp
/// Checked numpy inputs of the Python module (see arrays.hpp).
#include "python/arrays.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace strux::python {
namespace {

/// "(480, 640)".
std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += (i ? ", " : "") + std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// `obj` as a numpy array, else ValueError naming `name` and `expected`.
py::array RequireArray(const py::handle& obj, const std::string& name,
                       const std::string& expected) {
  if (!py::isinstance<py::array>(obj)) {
    ThrowBadArgument(name, "expected " + expected + ", got " + DescribeObject(obj));
  }
  return py::reinterpret_borrow<py::array>(obj);
}

/// ValueError unless `a` is C-contiguous (the buffer is read row by row).
void RequireContiguous(const py::array& a, const std::string& name) {
  if (!(a.flags() & py::array::c_style)) {
    ThrowBadArgument(name,
                     "array is not C-contiguous (a slice, transpose or view?); pass "
                     "numpy.ascontiguousarray(" +
                         name + ")");
  }
}

/// ValueError unless `a` is (height, width[, channels]).
void RequireImageShape(const py::array& a, const std::string& name, int width, int height,
                       int channels, const std::string& expected) {
  const bool ok = a.ndim() == (channels == 1 ? 2 : 3) && a.shape(0) == height &&
                  a.shape(1) == width && (channels == 1 || a.shape(2) == channels);
  if (!ok) {
    ThrowBadArgument(name, "expected " + expected + " of shape (" + std::to_string(height) + ", " +
                               std::to_string(width) +
                               (channels == 1 ? "" : ", " + std::to_string(channels)) +
                               ") (the depth image's size), got shape " + ShapeText(a));
  }
}

/// A copy of the C-contiguous `a` of element type T as an image.
template <typename T>
Image<T> CopyImage(const py::array& a, int width, int height, int channels) {
  Image<T> out(width, height, channels);
  std::memcpy(out.data.data(), a.data(), out.data.size() * sizeof(T));
  return out;
}

/// Raw depth from float32 metres (kFloatDepthScale; see arrays.hpp).
Image<uint16_t> RawFromMetres(const py::array& a, int width, int height) {
  Image<uint16_t> raw(width, height, 1, 0);
  const auto* m = static_cast<const float*>(a.data());
  const double max_m = 65534.0 / kFloatDepthScale;
  for (size_t i = 0; i < raw.data.size(); ++i) {
    const double z = m[i];
    if (std::isfinite(z) && z > 0.0 && z <= max_m) {
      raw.data[i] = static_cast<uint16_t>(std::lround(z * kFloatDepthScale));
    }
  }
  return raw;
}

/// The finite float64 values of a numeric array or sequence with `count` elements after
/// flattening, else ValueError naming `name` and `expected`.
std::vector<double> FiniteValues(const py::handle& obj, const std::string& name,
                                 const std::string& expected, size_t count) {
  // ensure() returns a null array (and clears the error) for what numpy cannot convert.
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || static_cast<size_t>(a.size()) != count) {
    ThrowBadArgument(name, "expected " + expected + ", got " + DescribeObject(obj));
  }
  std::vector<double> v(a.data(), a.data() + count);
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(v[i])) {
      ThrowBadArgument(name, "element " + std::to_string(i) + " is not finite (" +
                                 std::to_string(v[i]) + "); expected " + expected);
    }
  }
  return v;
}

}  // namespace

void ThrowBadArgument(const std::string& name, const std::string& message) {
  throw py::value_error(name + ": " + message);
}

std::string DescribeObject(const py::handle& obj) {
  if (obj.is_none()) return "None";
  if (py::isinstance<py::array>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    return py::str(a.dtype()).cast<std::string>() + " array of shape " + ShapeText(a);
  }
  return py::str(obj.get_type().attr("__name__")).cast<std::string>();
}

DepthImage DepthFromArray(const py::handle& depth, double depth_scale) {
  const std::string expected = "a 2-D uint16 (raw) or float32 (metres) array";
  const py::array a = RequireArray(depth, "depth", expected);
  if (a.ndim() != 2)
    ThrowBadArgument("depth", "expected " + expected + ", got " + DescribeObject(a));
  RequireContiguous(a, "depth");
  const int w = static_cast<int>(a.shape(1)), h = static_cast<int>(a.shape(0));
  DepthImage out;
  if (py::isinstance<py::array_t<uint16_t>>(a)) {
    if (!(std::isfinite(depth_scale) && depth_scale > 0.0)) {
      ThrowBadArgument("depth_scale",
                       "expected raw units per metre > 0, got " + std::to_string(depth_scale));
    }
    out.raw = CopyImage<uint16_t>(a, w, h, 1);
    out.depth_scale = depth_scale;
  } else if (py::isinstance<py::array_t<float>>(a)) {
    out.raw = RawFromMetres(a, w, h);
    out.depth_scale = kFloatDepthScale;
  } else {
    ThrowBadArgument("depth", "expected " + expected + ", got " + DescribeObject(a) +
                                  " (convert with depth.astype(numpy.float32) for metres)");
  }
  return out;
}

ColorImage ColorFromArray(const py::handle& rgb, int width, int height) {
  if (rgb.is_none()) return {};
  const std::string expected = "an (H, W, 3) uint8 RGB array";
  const py::array a = RequireArray(rgb, "rgb", expected);
  if (!py::isinstance<py::array_t<uint8_t>>(a)) {
    ThrowBadArgument("rgb", "expected " + expected + ", got " + DescribeObject(a));
  }
  RequireImageShape(a, "rgb", width, height, 3, "a uint8 RGB array");
  RequireContiguous(a, "rgb");
  return CopyImage<uint8_t>(a, width, height, 3);
}

PinholeCamera CameraFromK(const py::handle& K, int width, int height) {
  const std::string expected = "a 3x3 intrinsic matrix or (fx, fy, cx, cy)";
  py::ssize_t n = -1;
  if (py::isinstance<py::array>(K))
    n = py::reinterpret_borrow<py::array>(K).size();
  else if (py::isinstance<py::sequence>(K) && !py::isinstance<py::str>(K))
    n = py::len(K);
  if (n != 9 && n != 4)
    ThrowBadArgument("K", "expected " + expected + ", got " + DescribeObject(K));
  const std::vector<double> k = FiniteValues(K, "K", expected, static_cast<size_t>(n));
  PinholeCamera cam;
  if (n == 4) {
    cam = {k[0], k[1], k[2], k[3], width, height};
  } else {
    if (k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
      ThrowBadArgument("K",
                       "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew), got a "
                       "matrix with K[0,1]=" +
                           std::to_string(k[1]) + ", last row (" + std::to_string(k[6]) + ", " +
                           std::to_string(k[7]) + ", " + std::to_string(k[8]) + ")");
    }
    cam = {k[0], k[4], k[2], k[5], width, height};
  }
  if (cam.fx == 0.0 || cam.fy == 0.0) ThrowBadArgument("K", "fx and fy must be non-zero");
  return cam;
}

std::optional<Eigen::Isometry3d> PoseFromArray(const py::handle& pose) {
  if (pose.is_none()) return std::nullopt;
  const std::string expected = "a 4x4 camera-to-world matrix";
  if (!py::isinstance<py::array>(pose) && !py::isinstance<py::sequence>(pose)) {
    ThrowBadArgument("pose", "expected " + expected + ", got " + DescribeObject(pose));
  }
  const std::vector<double> v = FiniteValues(pose, "pose", expected, 16);
  const Eigen::Matrix4d M =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
    ThrowBadArgument("pose", "last row must be (0, 0, 0, 1)");
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-4 || R.determinant() < 0.0) {
    ThrowBadArgument("pose", "the rotation part is not a rotation (R^T R - I up to " +
                                 std::to_string(err) + ", det " + std::to_string(R.determinant()) +
                                 ")");
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

std::optional<Eigen::Vector3d> DirectionFromObject(const py::handle& v, const std::string& name) {
  if (v.is_none()) return std::nullopt;
  const std::vector<double> x = FiniteValues(v, name, "3 finite numbers (x, y, z)", 3);
  const Eigen::Vector3d d(x[0], x[1], x[2]);
  if (d.norm() < 1e-9) ThrowBadArgument(name, "must not be the zero vector");
  return d.normalized();
}

semantics::LabelMap LabelsFromArrays(const py::handle& labels, const py::handle& confidence,
                                     int width, int height) {
  semantics::LabelMap out;
  if (labels.is_none()) {
    if (!confidence.is_none()) ThrowBadArgument("confidence", "given without labels");
    return out;
  }
  const std::string expected = "a 2-D uint8 or uint16 array of class ids";
  const py::array l = RequireArray(labels, "labels", expected);
  const bool u8 = py::isinstance<py::array_t<uint8_t>>(l);
  if (!u8 && !py::isinstance<py::array_t<uint16_t>>(l)) {
    ThrowBadArgument("labels", "expected " + expected + ", got " + DescribeObject(l));
  }
  RequireImageShape(l, "labels", width, height, 1, "class ids");
  RequireContiguous(l, "labels");
  if (u8) {
    const Image<uint8_t> ids = CopyImage<uint8_t>(l, width, height, 1);
    out.labels = Image<uint16_t>(width, height);
    std::copy(ids.data.begin(), ids.data.end(), out.labels.data.begin());
  } else {
    out.labels = CopyImage<uint16_t>(l, width, height, 1);
  }
  out.confidence = Image<float>(width, height, 1, 1.0f);
  if (confidence.is_none()) return out;
  const std::string cexp = "a 2-D float32 array in [0, 1] or uint8 (255 = certain)";
  const py::array c = RequireArray(confidence, "confidence", cexp);
  RequireImageShape(c, "confidence", width, height, 1, "confidences");
  RequireContiguous(c, "confidence");
  if (py::isinstance<py::array_t<uint8_t>>(c)) {
    const Image<uint8_t> c8 = CopyImage<uint8_t>(c, width, height, 1);
    for (size_t i = 0; i < c8.data.size(); ++i) out.confidence.data[i] = c8.data[i] / 255.0f;
  } else if (py::isinstance<py::array_t<float>>(c)) {
    out.confidence = CopyImage<float>(c, width, height, 1);
    for (const float x : out.confidence.data) {
      if (!(x >= 0.0f && x <= 1.0f)) {
        ThrowBadArgument("confidence", "values must be in [0, 1], found " + std::to_string(x));
      }
    }
  } else {
    ThrowBadArgument("confidence", "expected " + cexp + ", got " + DescribeObject(c));
  }
  return out;
}

RgbdFrame FrameFromArrays(const py::handle& rgb, const py::handle& depth, const py::handle& K,
                          const py::handle& pose, double depth_scale, double timestamp,
                          size_t index) {
  RgbdFrame f;
  f.index = index;
  f.timestamp = timestamp;
  f.depth = DepthFromArray(depth, depth_scale);
  f.camera = CameraFromK(K, f.depth.width(), f.depth.height());
  f.color = ColorFromArray(rgb, f.depth.width(), f.depth.height());
  f.T_world_camera = PoseFromArray(pose);
  return f;
}

py::array KFromCamera(const PinholeCamera& c) {
  py::array_t<double> K({3, 3});
  auto k = K.mutable_unchecked<2>();
  const double values[3][3] = {{c.fx, 0.0, c.cx}, {0.0, c.fy, c.cy}, {0.0, 0.0, 1.0}};
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) k(r, col) = values[r][col];
  return K;
}

py::array MatrixFromPose(const Eigen::Isometry3d& T) {
  py::array_t<double> M({4, 4});
  auto m = M.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  return M;
}

py::array ArrayFromVector(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::memcpy(a.mutable_data(), v.data(), static_cast<size_t>(v.size()) * sizeof(double));
  return a;
}

}  // namespace strux::python
