// Grid set-up and the queries of D4.4 §4 (eq. 20).
#include "grids.hpp"

#include <mutex>

namespace sylva::map {

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    if (!OccGrid::isRegistered()) OccGrid::registerGrid();
  });
}

VdbMap::Grids make_grids(double voxel_size) {
  init_openvdb();
  auto transform = openvdb::math::Transform::createLinearTransform(voxel_size);
  transform->postTranslate(openvdb::Vec3d(0.5 * voxel_size));
  VdbMap::Grids g;
  g.occupancy = OccGrid::create(0);
  g.occupancy->setName("occupancy");
  g.occupancy->setTransform(transform);
  g.traversability = openvdb::FloatGrid::create(0.0f);
  g.traversability->setName("traversability");
  g.traversability->setTransform(transform->copy());
  return g;
}

namespace {
openvdb::Coord coord(const Eigen::Vector3i& k) { return {k.x(), k.y(), k.z()}; }
}  // namespace

std::optional<std::int16_t> VdbMap::occupancy_logodds_fixed(const Eigen::Vector3i& k) const {
  std::int16_t v = 0;
  if (!grids_->occupancy->tree().probeValue(coord(k), v)) return std::nullopt;
  return v;
}

VoxelState VdbMap::state(const Eigen::Vector3i& k) const {
  const auto v = occupancy_logodds_fixed(k);
  return !v ? VoxelState::Unknown : *v > 0 ? VoxelState::Occupied : VoxelState::Free;  // p > 0.5 (§4.2)
}

double VdbMap::occupancy_probability(const Eigen::Vector3d& p) const {
  const auto v = occupancy_logodds_fixed(key(p));
  return v ? probability(double(*v) / kLogOddsScale) : 0.5;  // D4.4 eq. (20)
}

std::optional<double> VdbMap::traversability_probability(const Eigen::Vector3d& p) const {
  float l = 0.0f;
  if (!grids_->traversability->tree().probeValue(coord(key(p)), l)) return std::nullopt;
  return probability(double(l));  // D4.4 eq. (20)
}

bool VdbMap::traversable(const Eigen::Vector3d& p) const {
  const auto t = traversability_probability(p);
  return state(p) == VoxelState::Occupied && t && *t > 0.5;
}

std::vector<OccupiedVoxel> VdbMap::occupied_voxels() const {
  std::vector<OccupiedVoxel> out;
  auto trav = grids_->traversability->getConstAccessor();
  for (auto it = grids_->occupancy->tree().cbeginValueOn(); it; ++it) {
    if (*it <= 0) continue;
    const openvdb::Coord c = it.getCoord();
    OccupiedVoxel v;
    v.key = {c.x(), c.y(), c.z()};
    v.center = center(v.key);
    v.p_occupancy = float(probability(double(*it) / kLogOddsScale));
    float l = 0.0f;
    if (trav.probeValue(c, l)) v.p_traversability = float(probability(double(l))), v.scored = true;
    out.push_back(v);
  }
  return out;
}

std::vector<OccupiedVoxel> VdbMap::occupied_voxels(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
  std::vector<OccupiedVoxel> out;
  auto occ = grids_->occupancy->getConstAccessor();
  auto trav = grids_->traversability->getConstAccessor();
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const openvdb::Coord c(x, y, z);
        std::int16_t o = 0;
        if (!occ.probeValue(c, o) || o <= 0) continue;
        OccupiedVoxel v;
        v.key = {x, y, z};
        v.center = center(v.key);
        v.p_occupancy = float(probability(double(o) / kLogOddsScale));
        float l = 0.0f;
        if (trav.probeValue(c, l)) v.p_traversability = float(probability(double(l))), v.scored = true;
        out.push_back(v);
      }
  return out;
}

void VdbMap::for_each_known(const std::function<void(const Eigen::Vector3i&, std::int16_t)>& visit) const {
  for (auto it = grids_->occupancy->tree().cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    visit(Eigen::Vector3i(c.x(), c.y(), c.z()), *it);
  }
}

std::size_t VdbMap::num_known() const { return std::size_t(grids_->occupancy->tree().activeVoxelCount()); }

std::size_t VdbMap::num_occupied() const {
  std::size_t n = 0;
  for (auto it = grids_->occupancy->tree().cbeginValueOn(); it; ++it) n += *it > 0;
  return n;
}

double VdbMap::memory_mb() const {
  return double(grids_->occupancy->memUsage() + grids_->traversability->memUsage()) / (1024.0 * 1024.0);
}

}  // namespace sylva::map
