#pragma once
// YAML configuration into plain structs with defaults.
//
// A config struct lists its fields once, KISS-ICP style defaults in the member
// initialisers, and a visit() that names them:
//
//   struct IcpConfig { double max_distance = 3.0; int max_iterations = 500;
//     template <class V> void visit(V& v) { v("max_distance", max_distance); v("max_iterations", max_iterations); } };
//
// Nested structs with a visit() are YAML maps. Keys missing from the file keep
// their defaults; a key the struct does not list is an error naming the key, so
// a typo never silently falls back to a default. yaml-cpp stays out of this
// header: the file is parsed into a ConfigNode tree first.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva {

struct ConfigNode {
  enum class Kind { Null, Scalar, Map, Sequence };
  Kind kind = Kind::Null;
  std::string scalar;
  struct Entry;             // {first: key, second: value}, like the std::pair it replaces:
  std::vector<Entry> map;   // in file order (a pair of the incomplete type breaks clang 14)
  std::vector<ConfigNode> sequence;
  int line = 0;  // 1-based, 0 if unknown
};
struct ConfigNode::Entry {
  std::string first;
  ConfigNode second;
};

// Parses YAML text; `source` names it in errors (a file path). Throws sylva::Error.
ConfigNode parse_yaml(const std::string& text, const std::string& source);
ConfigNode parse_yaml_file(const std::string& path);

namespace config_detail {

template <class T, class = void>
struct is_section : std::false_type {};
template <class T>
struct is_section<T, std::void_t<decltype(std::declval<T&>().visit(std::declval<int&>()))>> : std::true_type {};

template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

template <class T>
struct is_array : std::false_type {};
template <class T, std::size_t N>
struct is_array<std::array<T, N>> : std::true_type {};

// Scalar conversions, throwing sylva::Error with the key and location.
bool to_bool(const ConfigNode& n, const std::string& key, const std::string& where);
double to_double(const ConfigNode& n, const std::string& key, const std::string& where);
long long to_integer(const ConfigNode& n, const std::string& key, const std::string& where);
[[noreturn]] void fail(const std::string& what, const ConfigNode& n, const std::string& where);

class Reader {
 public:
  Reader(const ConfigNode& node, std::string prefix, std::string source)
      : node_(node), prefix_(std::move(prefix)), source_(std::move(source)) {}

  template <class T>
  void operator()(const char* name, T& value) {
    for (const auto& [k, child] : node_.map) {
      if (k != name) continue;
      read(child, prefix_.empty() ? std::string(name) : prefix_ + "." + name, value);
      known_.push_back(k);
    }
  }

  // After visit(): every key in the map must be one the struct listed.
  void check_unknown() const;

  template <class T>
  void read(const ConfigNode& n, const std::string& key, T& value) {
    if constexpr (is_section<T>::value) {
      if (n.kind == ConfigNode::Kind::Null) return;  // "section:" with nothing under it
      if (n.kind != ConfigNode::Kind::Map) fail((key.empty() ? std::string("the config") : "'" + key + "'") + " must be a map of settings", n, source_);
      Reader sub(n, key, source_);
      value.visit(sub);
      sub.check_unknown();
    } else if constexpr (std::is_same_v<T, bool>) {
      value = to_bool(n, key, source_);
    } else if constexpr (std::is_integral_v<T>) {
      const long long v = to_integer(n, key, source_);
      if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          static_cast<unsigned long long>(v) > static_cast<unsigned long long>(std::numeric_limits<T>::max()))
        fail("'" + key + "' is out of range", n, source_);
      value = static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      value = static_cast<T>(to_double(n, key, source_));
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (n.kind != ConfigNode::Kind::Scalar) fail("'" + key + "' must be a string", n, source_);
      value = n.scalar;
    } else if constexpr (is_vector<T>::value) {
      if (n.kind != ConfigNode::Kind::Sequence) fail("'" + key + "' must be a list", n, source_);
      value.clear();
      value.resize(n.sequence.size());
      for (std::size_t i = 0; i < n.sequence.size(); ++i)
        read(n.sequence[i], key + "[" + std::to_string(i) + "]", value[i]);
    } else if constexpr (is_array<T>::value) {
      if (n.kind != ConfigNode::Kind::Sequence || n.sequence.size() != value.size())
        fail("'" + key + "' must be a list of " + std::to_string(value.size()) + " values", n, source_);
      for (std::size_t i = 0; i < value.size(); ++i)
        read(n.sequence[i], key + "[" + std::to_string(i) + "]", value[i]);
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

 private:
  const ConfigNode& node_;
  std::string prefix_, source_;
  std::vector<std::string> known_;
};

// Shortest text that reads back to the same double (".inf" for infinities).
std::string format_double(double v);
// A YAML double-quoted string.
std::string quote(const std::string& s);

// Emits YAML for a config struct (the inverse of Reader), deterministic text.
class Writer {
 public:
  explicit Writer(std::string& out, int indent = 0) : out_(out), indent_(indent) {}

  template <class T>
  void operator()(const char* name, const T& value) {
    out_.append(static_cast<std::size_t>(indent_), ' ');
    out_ += name;
    out_ += ':';
    if constexpr (is_section<T>::value) {
      out_ += '\n';
      Writer sub(out_, indent_ + 2);
      const_cast<T&>(value).visit(sub);  // visit() only reads through a Writer
    } else {
      out_ += ' ';
      scalar(value);
      out_ += '\n';
    }
  }

 private:
  template <class T>
  void scalar(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      out_ += v ? "true" : "false";
    } else if constexpr (std::is_integral_v<T>) {
      out_ += std::to_string(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      out_ += format_double(static_cast<double>(v));
    } else if constexpr (std::is_same_v<T, std::string>) {
      out_ += quote(v);
    } else if constexpr (is_vector<T>::value || is_array<T>::value) {
      out_ += '[';
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) out_ += ", ";
        scalar(v[i]);
      }
      out_ += ']';
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }
  std::string& out_;
  int indent_;
};

}  // namespace config_detail

// YAML text of a config struct: what load_config reads back to the same values.
template <class T>
std::string to_yaml(const T& config) {
  std::string out;
  config_detail::Writer w(out);
  const_cast<T&>(config).visit(w);
  return out;
}

// Fills `config` (already holding its defaults) from a parsed YAML tree.
template <class T>
void apply_config(const ConfigNode& root, T& config, const std::string& source) {
  config_detail::Reader r(root, "", source);
  r.read(root, "", config);
}

// Defaults overridden by the YAML file at `path`.
template <class T>
T load_config(const std::string& path) {
  T config{};
  apply_config(parse_yaml_file(path), config, path);
  return config;
}

}  // namespace sylva
