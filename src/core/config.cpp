#include "sylva/core/config.hpp"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace sylva {
namespace {

ConfigNode convert(const YAML::Node& y) {
  ConfigNode n;
  n.line = y.Mark().line >= 0 ? y.Mark().line + 1 : 0;
  switch (y.Type()) {
    case YAML::NodeType::Scalar:
      n.kind = ConfigNode::Kind::Scalar;
      n.scalar = y.Scalar();
      break;
    case YAML::NodeType::Sequence:
      n.kind = ConfigNode::Kind::Sequence;
      for (const auto& c : y) n.sequence.push_back(convert(c));
      break;
    case YAML::NodeType::Map:
      n.kind = ConfigNode::Kind::Map;
      for (const auto& kv : y) n.map.push_back({kv.first.as<std::string>(), convert(kv.second)});
      break;
    default:
      n.kind = ConfigNode::Kind::Null;
  }
  return n;
}

std::string location(const ConfigNode& n, const std::string& where) {
  return n.line > 0 ? where + ":" + std::to_string(n.line) : where;
}

}  // namespace

ConfigNode parse_yaml(const std::string& text, const std::string& source) {
  try {
    ConfigNode root = convert(YAML::Load(text));
    // Duplicate keys would make "which one wins" depend on the parser: reject them.
    std::vector<const ConfigNode*> stack = {&root};
    while (!stack.empty()) {
      const ConfigNode* n = stack.back();
      stack.pop_back();
      for (std::size_t i = 0; i < n->map.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j)
          if (n->map[i].first == n->map[j].first)
            throw Error("duplicate config key '" + n->map[i].first + "'", location(n->map[i].second, source));
        stack.push_back(&n->map[i].second);
      }
      for (const auto& c : n->sequence) stack.push_back(&c);
    }
    return root;
  } catch (const YAML::Exception& e) {
    throw Error("invalid YAML: " + e.msg, source + ":" + std::to_string(e.mark.line + 1));
  }
}

ConfigNode parse_yaml_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open config file", path);
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_yaml(ss.str(), path);
}

namespace config_detail {

void fail(const std::string& what, const ConfigNode& n, const std::string& where) {
  throw Error("config: " + what, location(n, where));
}

void Reader::check_unknown() const {
  for (const auto& [k, child] : node_.map) {
    if (std::find(known_.begin(), known_.end(), k) == known_.end())
      fail("unknown key '" + (prefix_.empty() ? k : prefix_ + "." + k) + "'", child, source_);
  }
}

bool to_bool(const ConfigNode& n, const std::string& key, const std::string& where) {
  if (n.kind == ConfigNode::Kind::Scalar) {
    std::string s = n.scalar;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    if (s == "true" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "no" || s == "off") return false;
  }
  fail("'" + key + "' expects true or false, got '" + n.scalar + "'", n, where);
}

double to_double(const ConfigNode& n, const std::string& key, const std::string& where) {
  if (n.kind == ConfigNode::Kind::Scalar && !n.scalar.empty()) {
    const std::string& s = n.scalar;
    if (s == ".inf" || s == "inf") return INFINITY;
    if (s == "-.inf" || s == "-inf") return -INFINITY;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() + s.size() && errno == 0 && std::isfinite(v)) return v;
  }
  fail("'" + key + "' expects a number, got '" + n.scalar + "'", n, where);
}

long long to_integer(const ConfigNode& n, const std::string& key, const std::string& where) {
  if (n.kind == ConfigNode::Kind::Scalar && !n.scalar.empty()) {
    const std::string& s = n.scalar;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end == s.c_str() + s.size() && errno == 0) return v;
  }
  fail("'" + key + "' expects an integer, got '" + n.scalar + "'", n, where);
}

std::string format_double(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  // Keep it a YAML float, not an int, so the type shows in the file.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace config_detail
}  // namespace sylva
