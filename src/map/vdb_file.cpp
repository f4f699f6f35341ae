// .vdb files (OpenVDB native: both grids, metadata with resolution and parameters) and the
// classified point cloud of D4.4 §1.
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <openvdb/io/Stream.h>

#include "map_file.hpp"
#include "tile_store.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"

namespace sylva::map {

namespace {

constexpr const char* kFormat = "sylva-map";
constexpr int kVersion = 1;

// The config as file metadata, one double per field (visit() names them).
// Sections (MapConfig::window) say how the map is held, not what it is: not in the file.
struct MetaWriter {
  openvdb::MetaMap& meta;
  void operator()(const char* name, double v) { meta.insertMeta(name, openvdb::DoubleMetadata(v)); }
  template <class Section>
  void operator()(const char*, const Section&) {}
};
struct MetaReader {
  const openvdb::MetaMap& meta;
  const std::string& path;
  void operator()(const char* name, double& v) {
    const auto m = meta.getMetadata<openvdb::DoubleMetadata>(name);
    if (!m) throw Error(std::string("map file lacks metadata '") + name + "'", path);
    v = m->value();
  }
  template <class Section>
  void operator()(const char*, Section&) {}
};

}  // namespace

void write_map_file(const std::string& path, const VdbMap::Grids& grids, const MapConfig& config) {
  openvdb::MetaMap meta;
  meta.insertMeta("sylva_format", openvdb::StringMetadata(kFormat));
  meta.insertMeta("sylva_version", openvdb::Int32Metadata(kVersion));
  meta.insertMeta("occupancy_logodds_scale", openvdb::DoubleMetadata(kLogOddsScale));
  MetaWriter w{meta};
  const_cast<MapConfig&>(config).visit(w);  // visit() only reads through a MetaWriter
  openvdb::GridCPtrVec list{grids.occupancy, grids.traversability};
  write_file_atomic(path, [&](std::ostream& os) { openvdb::io::Stream(os).write(list, meta); });
}

MapFile read_map_file(const std::string& path) {
  init_openvdb();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open file", path);
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
  try {
    // Read now, not delayed: delayed loading copies the stream into a temporary file first, and
    // the window moves the leaves into another tree and rewrites the tile files.
    openvdb::io::Stream stream(in, /*delayLoad=*/false);
    grids = stream.getGrids();
    meta = stream.getMetadata();
  } catch (const openvdb::Exception& e) {
    throw Error(std::string("not a readable .vdb file: ") + e.what(), path);
  }
  const auto format = meta->getMetadata<openvdb::StringMetadata>("sylva_format");
  if (!format || format->value() != kFormat) throw Error("not a sylva map (.vdb without sylva_format)", path);
  const auto scale = meta->getMetadata<openvdb::DoubleMetadata>("occupancy_logodds_scale");
  if (!scale || scale->value() != kLogOddsScale) throw Error("map file has another log-odds scale", path);
  MapFile f;
  MetaReader r{*meta, path};
  f.config.visit(r);
  for (const auto& g : *grids) {
    if (g->getName() == "occupancy") f.grids.occupancy = openvdb::gridPtrCast<OccGrid>(g);
    if (g->getName() == "traversability") f.grids.traversability = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
  }
  if (!f.grids.occupancy || !f.grids.traversability)
    throw Error("map file lacks the occupancy (int16) or traversability (float) grid", path);
  return f;
}

void move_leaves(VdbMap::Grids& from, VdbMap::Grids& to) {
  std::vector<OccLeaf*> occ;
  from.occupancy->tree().stealNodes(occ);
  for (OccLeaf* leaf : occ) to.occupancy->tree().addLeaf(leaf);
  std::vector<TravLeaf*> trav;
  from.traversability->tree().stealNodes(trav);
  for (TravLeaf* leaf : trav) to.traversability->tree().addLeaf(leaf);
}

void VdbMap::save(const std::string& path) const { write_map_file(path, *grids_, config_); }

VdbMap VdbMap::load(const std::string& path) {
  if (!std::filesystem::is_directory(path)) {
    MapFile f = read_map_file(path);
    VdbMap map(f.config);
    *map.grids_ = std::move(f.grids);
    return map;
  }
  // A windowed map's tiles (write_tiles): one map of them all, in file-name order.
  const std::vector<std::string> tiles = tile_files(path);
  if (tiles.empty()) throw Error("no map tiles (tile_*.vdb) in the directory", path);
  std::optional<VdbMap> map;
  for (const std::string& t : tiles) {
    MapFile f = read_map_file(t);
    if (!map) map.emplace(f.config);
    else if (f.config.voxel_size != map->config_.voxel_size) throw Error("map tiles of another voxel size", t);
    move_leaves(f.grids, *map->grids_);
  }
  return std::move(*map);
}

PointCloud classified_cloud(const VdbMap& map) { return classified_cloud(map.occupied_voxels()); }

PointCloud classified_cloud(const std::vector<OccupiedVoxel>& voxels) {
  PointCloud cloud;
  cloud.xyz.reserve(voxels.size());
  ExtraField p_occ{"p_occ", {}}, p_trav{"p_trav", {}}, trav{"traversable", {}};
  for (const OccupiedVoxel& v : voxels) {
    cloud.xyz.push_back(v.center);
    p_occ.values.push_back(v.p_occupancy);
    p_trav.values.push_back(v.p_traversability);
    trav.values.push_back(v.p_traversability > 0.5f ? 1.0 : 0.0);  // §4.1 threshold
  }
  cloud.extras = {std::move(p_occ), std::move(p_trav), std::move(trav)};
  return cloud;
}

}  // namespace sylva::map
