#include "io/config_yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

namespace strux::io {

namespace {

/// The line of `n` for messages ("line N"), or "" when yaml-cpp has no mark.
std::string LineOf(const YAML::Node& n) {
  const int line = n.Mark().line;
  return line >= 0 ? "line " + std::to_string(line + 1) + ": " : "";
}

/// Depth-first walk for CheckNoDuplicateKeys. Aliases can make the node graph large, so the
/// walk stops at a fixed depth (YAML this deep is not a config anyway).
void CheckKeys(const YAML::Node& node, const std::string& source, int depth) {
  if (depth > 64) throw InputError(source, LineOf(node) + "YAML nested more than 64 levels deep");
  if (node.IsSequence()) {
    for (const auto& item : node) CheckKeys(item, source, depth + 1);
    return;
  }
  if (!node.IsMap()) return;
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    if (kv.first.IsScalar()) {
      const std::string& key = kv.first.Scalar();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        throw InputError(source, LineOf(kv.first) + "duplicate key '" + key +
                                     "' (a key may appear once per map)");
      }
      seen.push_back(key);
    }
    CheckKeys(kv.second, source, depth + 1);
  }
}

}  // namespace

void CheckNoDuplicateKeys(const YAML::Node& node, const std::string& source) {
  CheckKeys(node, source, 0);
}

YAML::Node ParseYamlText(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, "YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                                 ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("cannot parse YAML: ") + e.what());
  }
  CheckNoDuplicateKeys(root, source);
  return root;
}

YAML::Node LoadYamlFile(const std::string& path) {
  RequireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return ParseYamlText(text.str(), path);
}

namespace yaml_detail {

namespace {
std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}
}  // namespace

bool ParseDouble(const std::string& s, double& out) {
  const std::string l = Lower(s);
  if (l == ".inf" || l == "+.inf") {
    out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (l == "-.inf") {
    out = -std::numeric_limits<double>::infinity();
    return true;
  }
  if (l == ".nan") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE;
}

bool ParseInt(const std::string& s, long long& out) {
  if (s.empty()) return false;
  size_t i = (s[0] == '-' || s[0] == '+') ? 1 : 0;
  if (i == s.size()) return false;
  for (size_t j = i; j < s.size(); ++j) {
    if (!std::isdigit(static_cast<unsigned char>(s[j]))) return false;
  }
  errno = 0;
  out = std::strtoll(s.c_str(), nullptr, 10);
  return errno != ERANGE;
}

bool ParseBool(const std::string& s, bool& out) {
  const std::string l = Lower(s);
  if (l == "true" || l == "yes" || l == "on") {
    out = true;
    return true;
  }
  if (l == "false" || l == "no" || l == "off") {
    out = false;
    return true;
  }
  return false;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[40];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof(buf), "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string FormatFloat(float v) {
  if (!std::isfinite(v)) return FormatDouble(v);
  char buf[40];
  for (int prec = 6; prec <= 9; ++prec) {
    std::snprintf(buf, sizeof(buf), "%.*g", prec, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return buf;
}

std::string Describe(const YAML::Node& n) {
  if (!n || n.IsNull()) return "nothing";
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  return "'" + n.Scalar() + "'";
}

std::string Key(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

std::string Emit(const YAML::Node& node) {
  YAML::Emitter out;
  out << node;
  return std::string(out.c_str()) + "\n";
}

}  // namespace yaml_detail
}  // namespace strux::io
