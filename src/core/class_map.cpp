#include "sylva/core/class_map.hpp"

#include <utility>

#include "sylva/core/classes.hpp"
#include "sylva/core/config.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"

namespace sylva {

// data/classes/*.yaml as (stem, text), generated at configure time (src/core/CMakeLists.txt).
const std::vector<std::pair<std::string, std::string>>& class_map_files();

std::uint16_t ClassMap::operator()(int id) const {
  const auto it = to_sylva.find(id);
  return it == to_sylva.end() ? 0 : it->second;
}

ClassMap parse_class_map(const std::string& yaml, const std::string& source) {
  const ConfigNode root = parse_yaml(yaml, source);
  ClassMap m;
  for (const auto& [key, node] : root.map) {
    if (key == "name") m.name = node.scalar;
    if (key != "to_sylva") continue;
    if (node.kind != ConfigNode::Kind::Map) throw Error("'to_sylva' must be a map of class ids", source);
    for (const auto& [from, to] : node.map) {
      try {
        const int a = std::stoi(from), b = std::stoi(to.scalar);
        if (b < 0 || b >= kNumClasses) throw Error("sylva class id out of range");
        m.to_sylva[a] = std::uint16_t(b);
      } catch (const std::exception&) {
        throw Error("bad class id mapping '" + from + ": " + to.scalar + "'", source + ":" + std::to_string(to.line));
      }
    }
  }
  if (m.to_sylva.empty()) throw Error("class map has no 'to_sylva' entries", source);
  return m;
}

ClassMap load_class_map(const std::string& path) { return parse_class_map(read_file(path), path); }

const ClassMap& builtin_class_map(const std::string& name) {
  static const std::vector<ClassMap> maps = [] {
    std::vector<ClassMap> v;
    for (const auto& [stem, text] : class_map_files()) {
      v.push_back(parse_class_map(text, "data/classes/" + stem + ".yaml"));
      v.back().name = stem;
    }
    return v;
  }();
  for (const ClassMap& m : maps)
    if (m.name == name) return m;
  throw Error("no built-in class map of that name (data/classes/)", name);
}

std::vector<std::string> builtin_class_map_names() {
  std::vector<std::string> names;
  for (const auto& f : class_map_files()) names.push_back(f.first);
  return names;
}

}  // namespace sylva
