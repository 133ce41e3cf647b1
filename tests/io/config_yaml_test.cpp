// YAML config I/O over the VisitFields convention: round trips and every error path.
#include "io/config_yaml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "strux/detection/plane_detector.hpp"
#include "tests/io/fixtures.hpp"

namespace strux::io {
namespace test_cfg {

enum class Mode { kFast, kAccurate };

struct Inner {
  double tolerance_m = 0.01;
  int max_count = 5;
  std::vector<double> weights{1.0, 0.5};
  void Validate() const {
    if (!(tolerance_m > 0.0)) throw std::invalid_argument("tolerance_m must be > 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("tolerance_m", self.tolerance_m);
    v("max_count", self.max_count);
    v("weights", self.weights);
  }
};

struct Outer {
  Mode mode = Mode::kFast;
  float gain = 1.5f;
  size_t budget = 100;
  bool enabled = true;
  std::string name = "default";
  Eigen::Vector3d gravity{0, 0, -1};
  Inner inner;
  Inner second;
  void Validate() const {
    inner.Validate();
    second.Validate();
    if (budget == 0) throw std::invalid_argument("budget must be > 0");
  }
  template <class Self, class V>
  static void VisitFields(Self& self, V& v) {
    v("mode", self.mode);
    v("gain", self.gain);
    v("budget", self.budget);
    v("enabled", self.enabled);
    v("name", self.name);
    v("gravity", self.gravity);
    v("inner", self.inner);
    v("second", self.second);
  }
};

}  // namespace test_cfg
}  // namespace strux::io

namespace strux {
template <>
struct EnumNames<io::test_cfg::Mode> {
  static constexpr std::array<std::pair<io::test_cfg::Mode, const char*>, 2> kTable{
      {{io::test_cfg::Mode::kFast, "fast"}, {io::test_cfg::Mode::kAccurate, "accurate"}}};
};
}  // namespace strux

namespace strux::io {
namespace {

using strux::testing::TempDir;
using strux::testing::WriteText;
using test_cfg::Inner;
using test_cfg::Mode;
using test_cfg::Outer;

Outer NonDefaultOuter() {
  Outer c;
  c.mode = Mode::kAccurate;
  c.gain = 0.1f;
  c.budget = 12345678901ull;
  c.enabled = false;
  c.name = "a name: with 'quotes' # and a hash";
  c.gravity = {0.1, -0.2, 0.3};
  c.inner.tolerance_m = 0.1;  // not exactly representable: must still round-trip exactly
  c.inner.max_count = -7;
  c.inner.weights = {1.0 / 3.0, 2e-9, -4.5};
  c.second.weights = {};
  return c;
}

void ExpectEqual(const Outer& a, const Outer& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.gain, b.gain);
  EXPECT_EQ(a.budget, b.budget);
  EXPECT_EQ(a.enabled, b.enabled);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.gravity, b.gravity);
  for (const auto* p : {&a.inner, &a.second}) {
    const Inner& q = p == &a.inner ? b.inner : b.second;
    EXPECT_EQ(p->tolerance_m, q.tolerance_m);
    EXPECT_EQ(p->max_count, q.max_count);
    EXPECT_EQ(p->weights, q.weights);
  }
}

TEST(ConfigYaml, RoundTripsEveryFieldType) {
  const Outer c = NonDefaultOuter();
  const std::string text = ConfigToYaml(c);
  const Outer back = ConfigFromYaml<Outer>(YAML::Load(text), "<string>");
  ExpectEqual(c, back);
  // Keys are the field names; enums by name; doubles in shortest exact form.
  EXPECT_NE(text.find("mode: accurate"), std::string::npos) << text;
  EXPECT_NE(text.find("tolerance_m: 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("enabled: false"), std::string::npos) << text;
  EXPECT_NE(text.find("gain: 0.1\n"), std::string::npos) << text;  // float in float precision
  // And again through a file.
  TempDir tmp;
  const std::string path = tmp.str() + "/c.yaml";
  WriteText(path, text);
  ExpectEqual(c, LoadConfigYaml<Outer>(path));
}

TEST(ConfigYaml, MissingKeysKeepDefaultsAndEmptyFileIsDefault) {
  const Outer d;
  const Outer c = ConfigFromYaml<Outer>(YAML::Load("inner:\n  max_count: 9\n"), "x");
  EXPECT_EQ(c.inner.max_count, 9);
  EXPECT_EQ(c.inner.tolerance_m, d.inner.tolerance_m);
  EXPECT_EQ(c.name, d.name);
  TempDir tmp;
  WriteText(tmp.str() + "/empty.yaml", "");
  EXPECT_EQ(LoadConfigYaml<Outer>(tmp.str() + "/empty.yaml").budget, d.budget);
}

TEST(ConfigYaml, AcceptsYamlSpellings) {
  const Outer c = ConfigFromYaml<Outer>(
      YAML::Load("enabled: no\ngain: 2\ninner: {tolerance_m: 1e-3, weights: [1, .inf]}\n"), "x");
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.gain, 2.0f);
  EXPECT_EQ(c.inner.tolerance_m, 1e-3);
  ASSERT_EQ(c.inner.weights.size(), 2u);
  EXPECT_TRUE(std::isinf(c.inner.weights[1]));
}

/// Loads `yaml` from a file and expects InputError naming the file and containing `needle`.
void ExpectYamlError(const std::string& yaml, const std::string& needle) {
  TempDir tmp;
  const std::string path = tmp.str() + "/bad.yaml";
  WriteText(path, yaml);
  try {
    LoadConfigYaml<Outer>(path);
    ADD_FAILURE() << "no error for: " << yaml;
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path);
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << "'" << needle << "' not in: " << what;
  }
}

TEST(ConfigYaml, ErrorsNameFileKeyPathAndProblem) {
  ExpectYamlError("inner:\n  tolerence_m: 0.1\n",
                  "key 'inner.tolerence_m': unknown key (valid here: tolerance_m, max_count");
  ExpectYamlError("colour: red\n", "key 'colour': unknown key");
  ExpectYamlError("inner:\n  max_count: lots\n", "key 'inner.max_count': expected an integer");
  ExpectYamlError("inner:\n  max_count: 2.5\n", "key 'inner.max_count': expected an integer");
  ExpectYamlError("budget: -1\n", "key 'budget': expected a non-negative integer");
  ExpectYamlError("gain: fast\n", "key 'gain': expected a number, got 'fast'");
  ExpectYamlError("enabled: maybe\n", "key 'enabled': expected true or false");
  ExpectYamlError("mode: slow\n", "key 'mode': unknown value 'slow' (valid: fast, accurate)");
  ExpectYamlError("gravity: [0, 0]\n", "key 'gravity': expected a list of 3 numbers");
  ExpectYamlError("inner:\n  weights: [1, x]\n", "key 'inner.weights[1]': expected a number");
  ExpectYamlError("inner: 3\n", "key 'inner': expected a map of fields");
  ExpectYamlError("name: [a, b]\n", "key 'name': expected a single value");
  ExpectYamlError("- 1\n- 2\n", "top level: expected a map");
  ExpectYamlError("second:\n  tolerance_m: 0\n",
                  "key 'second': invalid value: tolerance_m must be > 0");
  ExpectYamlError("budget: 0\n", "top level: invalid value: budget must be > 0");
  ExpectYamlError("inner: {max_count: 1\n", "YAML syntax error at line");
  ExpectYamlError("inner:\n  max_count: 99999999999\n", "integer out of range");
}

TEST(ConfigYaml, MissingFile) {
  try {
    LoadConfigYaml<Outer>("/no/such/config.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "/no/such/config.yaml");
    EXPECT_NE(std::string(e.what()).find("file not found"), std::string::npos);
  }
}

TEST(ConfigYaml, SectionOfALargerConfig) {
  TempDir tmp;
  const std::string path = tmp.str() + "/pipeline.yaml";
  WriteText(path, "detector:\n  budget: 7\n  inner: {max_count: 3}\nother_stage: {x: 1}\n");
  const Outer c = LoadConfigYaml<Outer>(path, "detector");
  EXPECT_EQ(c.budget, 7u);
  EXPECT_EQ(c.inner.max_count, 3);
  // Errors carry the section in the key path.
  WriteText(path, "detector:\n  inner: {max_cnt: 3}\n");
  try {
    LoadConfigYaml<Outer>(path, "detector");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'detector.inner.max_cnt'"), std::string::npos)
        << e.what();
  }
  // ConfigToYaml with a section writes what LoadConfigYaml with that section reads.
  Outer c2 = NonDefaultOuter();
  WriteText(path, ConfigToYaml(c2, "detector"));
  ExpectEqual(c2, LoadConfigYaml<Outer>(path, "detector"));
  // Without the section key the top level is the config itself.
  WriteText(path, "budget: 8\n");
  EXPECT_EQ(LoadConfigYaml<Outer>(path, "detector").budget, 8u);
}

// The shared sensor section: the range (which PreprocessConfig used to hold) and the nested
// depth noise model round-trip; a bad nested value names its key path and field.
TEST(ConfigYaml, SensorConfigRoundTripWithNestedDepthNoise) {
  SensorConfig c;
  c.max_depth_m = 4.25;
  c.min_depth_m = 0.45;
  c.depth_noise.sigma0_m = 0.002;
  c.depth_noise.quadratic_per_m = 0.0025;
  c.depth_noise.z0_m = 0.5;
  const std::string text = ConfigToYaml(c, "sensor");
  EXPECT_NE(text.find("sensor:\n  depth_noise:\n    sigma0_m: 0.002\n"), std::string::npos) << text;
  TempDir tmp{"cfg"};
  const std::string path = tmp.str() + "/sensor.yaml";
  WriteText(path, text);
  const SensorConfig back = LoadConfigYaml<SensorConfig>(path, "sensor");
  EXPECT_EQ(back.max_depth_m, 4.25);
  EXPECT_EQ(back.min_depth_m, 0.45);
  EXPECT_EQ(back.depth_noise.sigma0_m, 0.002);
  EXPECT_EQ(back.depth_noise.quadratic_per_m, 0.0025);
  EXPECT_EQ(back.depth_noise.z0_m, 0.5);
  EXPECT_EQ(ConfigToYaml(back, "sensor"), text);
  // A partial nested section keeps the other defaults.
  const auto partial =
      ConfigFromYaml<SensorConfig>(YAML::Load("depth_noise: {z0_m: 0.7}"), "cfg.yaml");
  EXPECT_EQ(partial.depth_noise.z0_m, 0.7);
  EXPECT_EQ(partial.depth_noise.sigma0_m, DepthNoiseModel{}.sigma0_m);
  EXPECT_EQ(partial.max_depth_m, SensorConfig{}.max_depth_m);
  try {
    ConfigFromYaml<SensorConfig>(YAML::Load("depth_noise: {sigma0_m: 0}"), "cfg.yaml", "sensor");
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cfg.yaml: key 'sensor.depth_noise': invalid value"), std::string::npos)
        << what;
    EXPECT_NE(what.find("sigma0_m"), std::string::npos) << what;
  }
  try {
    ConfigFromYaml<SensorConfig>(YAML::Load("max_depth_m: 0.1"), "cfg.yaml", "sensor");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor.max_depth_m"), std::string::npos) << e.what();
  }
}

// The noise model and the range are no longer stage fields: the old keys are unknown keys, named
// with their key path and the keys valid there.
TEST(ConfigYaml, OldPerStageSensorKeysAreRejected) {
  using detection::PlaneDetectorConfig;
  for (const char* key : {"organized: {noise_a_m: 0.002}", "ransac: {noise_b_per_m: 0.002}",
                          "preprocess: {max_depth_m: 5}", "preprocess: {min_depth_m: 0.2}"}) {
    try {
      ConfigFromYaml<PlaneDetectorConfig>(YAML::Load(key), "cfg.yaml", "detector");
      ADD_FAILURE() << key << " was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string yaml = key;
      const std::string path =
          "detector." + yaml.substr(0, yaml.find(':')) + "." +
          yaml.substr(yaml.find('{') + 1, yaml.find(':', yaml.find('{')) - yaml.find('{') - 1);
      EXPECT_NE(what.find("cfg.yaml: key '" + path + "': unknown key (valid here: "),
                std::string::npos)
          << what;
    }
  }
}

TEST(ConfigYaml, PlaneDetectorConfigRoundTrip) {
  using detection::Method;
  using detection::PlaneDetectorConfig;
  PlaneDetectorConfig c;
  c.method = Method::kRansac;
  c.preprocess.sample_angle_deg = 0.375;
  c.preprocess.euclidean_range = true;
  c.organized.merge_angle_deg = 12.5;
  c.organized.refine_boundaries = false;
  c.ransac.distance_threshold_m = 0.015;
  c.ransac.seed = 7;
  const std::string text = ConfigToYaml(c);
  const auto back = ConfigFromYaml<PlaneDetectorConfig>(YAML::Load(text), "<string>");
  EXPECT_EQ(ConfigToYaml(back), text);
  EXPECT_EQ(back.method, Method::kRansac);
  EXPECT_EQ(back.preprocess.sample_angle_deg, 0.375);
  EXPECT_TRUE(back.preprocess.euclidean_range);
  EXPECT_EQ(back.organized.merge_angle_deg, 12.5);
  EXPECT_FALSE(back.organized.refine_boundaries);
  EXPECT_EQ(back.ransac.distance_threshold_m, 0.015);
  EXPECT_EQ(back.ransac.seed, 7);
  EXPECT_NE(text.find("method: ransac"), std::string::npos);
  // The default config also round-trips, and a bad value is reported with its key path.
  EXPECT_EQ(ConfigToYaml(ConfigFromYaml<PlaneDetectorConfig>(
                YAML::Load(ConfigToYaml(PlaneDetectorConfig{})), "x")),
            ConfigToYaml(PlaneDetectorConfig{}));
  try {
    ConfigFromYaml<PlaneDetectorConfig>(YAML::Load("preprocess: {sample_angle_deg: 0}"),
                                        "cfg.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.yaml: key 'preprocess': invalid value"),
              std::string::npos)
        << e.what();
  }
  try {
    ConfigFromYaml<PlaneDetectorConfig>(YAML::Load("method: hough"), "cfg.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("valid: organized, ransac"), std::string::npos);
  }
}

}  // namespace
}  // namespace strux::io
