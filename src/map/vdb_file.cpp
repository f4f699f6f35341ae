// .vdb files (OpenVDB native: both grids, metadata with resolution and parameters) and the
// classified point cloud of D4.4 §1.
#include <fstream>
#include <sstream>

#include <openvdb/io/Stream.h>

#include "grids.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/file_util.hpp"

namespace sylva::map {

namespace {

constexpr const char* kFormat = "sylva-map";
constexpr int kVersion = 1;

// The config as file metadata, one double per field (visit() names them).
struct MetaWriter {
  openvdb::MetaMap& meta;
  void operator()(const char* name, double v) { meta.insertMeta(name, openvdb::DoubleMetadata(v)); }
};
struct MetaReader {
  const openvdb::MetaMap& meta;
  const std::string& path;
  void operator()(const char* name, double& v) {
    const auto m = meta.getMetadata<openvdb::DoubleMetadata>(name);
    if (!m) throw Error(std::string("map file lacks metadata '") + name + "'", path);
    v = m->value();
  }
};

}  // namespace

void VdbMap::save(const std::string& path) const {
  openvdb::MetaMap meta;
  meta.insertMeta("sylva_format", openvdb::StringMetadata(kFormat));
  meta.insertMeta("sylva_version", openvdb::Int32Metadata(kVersion));
  meta.insertMeta("occupancy_logodds_scale", openvdb::DoubleMetadata(kLogOddsScale));
  MetaWriter w{meta};
  const_cast<MapConfig&>(config_).visit(w);  // visit() only reads through a MetaWriter
  openvdb::GridCPtrVec grids{grids_->occupancy, grids_->traversability};
  write_file_atomic(path, [&](std::ostream& os) { openvdb::io::Stream(os).write(grids, meta); });
}

VdbMap VdbMap::load(const std::string& path) {
  init_openvdb();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open file", path);
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
  try {
    openvdb::io::Stream stream(in);
    grids = stream.getGrids();
    meta = stream.getMetadata();
  } catch (const openvdb::Exception& e) {
    throw Error(std::string("not a readable .vdb file: ") + e.what(), path);
  }
  const auto format = meta->getMetadata<openvdb::StringMetadata>("sylva_format");
  if (!format || format->value() != kFormat) throw Error("not a sylva map (.vdb without sylva_format)", path);
  const auto scale = meta->getMetadata<openvdb::DoubleMetadata>("occupancy_logodds_scale");
  if (!scale || scale->value() != kLogOddsScale) throw Error("map file has another log-odds scale", path);
  MapConfig config;
  MetaReader r{*meta, path};
  config.visit(r);
  VdbMap map(config);
  for (const auto& g : *grids) {
    if (g->getName() == "occupancy") map.grids_->occupancy = openvdb::gridPtrCast<OccGrid>(g);
    if (g->getName() == "traversability") map.grids_->traversability = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
  }
  if (!map.grids_->occupancy || !map.grids_->traversability)
    throw Error("map file lacks the occupancy (int16) or traversability (float) grid", path);
  return map;
}

PointCloud classified_cloud(const VdbMap& map) {
  const std::vector<OccupiedVoxel> voxels = map.occupied_voxels();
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
