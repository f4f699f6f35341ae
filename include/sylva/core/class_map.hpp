#pragma once
// A dataset's or a model's class ids -> sylva class ids (ARCHITECTURE.md "Ground-truth classes").
// The maps live as YAML in data/classes/*.yaml (`name:` and a map `to_sylva: {id: sylva id}`);
// those files are compiled into the library, so the binary needs no data path, and a user's own
// file loads the same way. Ids a map does not list map to 0 (unknown).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sylva {

struct ClassMap {
  std::string name;
  std::map<int, std::uint16_t> to_sylva;
  std::uint16_t operator()(int id) const;
};

// Throws sylva::Error naming the file and the bad entry.
ClassMap load_class_map(const std::string& path);
ClassMap parse_class_map(const std::string& yaml, const std::string& source);

// The maps of data/classes/ by file stem ("semantickitti", "rellis3d"); throws for another name.
const ClassMap& builtin_class_map(const std::string& name);
std::vector<std::string> builtin_class_map_names();

}  // namespace sylva
