// Scan integration into the VDB map (D4.4 §4): mark, merge, apply.
#include "sylva/map/vdb_map.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "grids.hpp"
#include "leaf_update.hpp"
#include "ray_batch.hpp"
#include "sylva/core/error.hpp"
#include "window.hpp"

namespace sylva::map {

namespace {

double ms_since(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

std::int16_t to_fixed(double l) { return std::int16_t(std::lround(l * kLogOddsScale)); }

// floor(k / 8) * 8 for negative keys too.
int floor8(int k) { return (k >> 3) * 8; }

}  // namespace

VdbMap::VdbMap(const MapConfig& config) : config_(config), grids_(std::make_unique<Grids>()),
                                          scratch_(std::make_unique<Scratch>()) {
  if (!(config.voxel_size > 0.0)) throw Error("map voxel_size must be positive", "voxel_size");
  if (!(config.max_range > 0.0)) throw Error("map max_range must be positive", "max_range");
  if (!(config.prob_hit > 0.5 && config.prob_hit < 1.0 && config.prob_miss > 0.0 && config.prob_miss < 0.5))
    throw Error("map needs 0.5 < prob_hit < 1 and 0 < prob_miss < 0.5", "prob_hit/prob_miss");
  if (!(config.clamp_min > 0.0 && config.clamp_min < 0.5 && config.clamp_max > 0.5 && config.clamp_max < 1.0) ||
      std::abs(log_odds(config.clamp_min)) * kLogOddsScale > 32000 ||
      std::abs(log_odds(config.clamp_max)) * kLogOddsScale > 32000)
    throw Error("map clamps must lie in (0, 0.5) and (0.5, 1) with |log-odds| < 15.6", "clamp_min/clamp_max");
  if (!(config.window.radius == 0.0 || config.window.radius >= config.max_range))
    throw Error("map window radius must be 0 (off) or at least max_range", "window.radius");
  if (config.window.radius > 0.0) window_ = std::make_unique<Window>();
  hit_ = to_fixed(log_odds(config.prob_hit));
  miss_ = to_fixed(log_odds(config.prob_miss));
  lo_ = to_fixed(log_odds(config.clamp_min));
  hi_ = to_fixed(log_odds(config.clamp_max));
  *grids_ = make_grids(config.voxel_size);
}

VdbMap::~VdbMap() = default;
VdbMap::VdbMap(VdbMap&&) noexcept = default;
VdbMap& VdbMap::operator=(VdbMap&&) noexcept = default;

Eigen::Vector3i VdbMap::key(const Eigen::Vector3d& p) const { return voxel_key(p, 1.0 / config_.voxel_size); }

Eigen::Vector3d VdbMap::center(const Eigen::Vector3i& k) const { return voxel_center(k, config_.voxel_size); }

namespace {

// One scan's geometry: the sensor origin in float (OctoMap's point3d), its voxel key, and the
// scratch blocks' box (relative keys start at `base`, a multiple of 8).
struct ScanFrame {
  float o[3];
  int ko[3];
  double res, inv;
  Eigen::Vector3i base, blocks;
};

// Ray ends (a long ray's end at max_range along it, OctoMap's computeUpdate arithmetic), hit
// flags and the bounding box of the blocks. Returns the number of rays.
std::size_t prepare_rays(const std::vector<Eigen::Vector3d>& points, const MapConfig& config, ScanFrame& f,
                         VdbMap::Scratch& s);
// Free space: rays in parallel, each thread into its own blocks; the hit code of every point.
std::size_t cast_rays(const ScanFrame& f, std::uint64_t scan, VdbMap::Scratch& s);
// OR of the threads' blocks (order-independent): the blocks of the first thread that worked.
detail::BlockMarks& merge_marks(const ScanFrame& f, std::uint64_t scan, VdbMap::Scratch& s);
// Distinct hit voxels, sorted by voxel then point so that eq. (19) sums in a fixed order.
void collect_hits(const std::vector<float>& logits, detail::BlockMarks& master, VdbMap::Scratch& s);
// The distinct tiles (window.cpp) of the blocks in `order`.
std::vector<VoxelKey> touched_tiles(const ScanFrame& f, const detail::BlockMarks& m, const std::vector<std::uint32_t>& order);

}  // namespace

struct VdbMap::Scratch {
  struct Local {
    detail::BlockMarks marks;
    detail::RayBatch batch;
    std::uint64_t scan = ~std::uint64_t(0);
  };
  SimdPath simd = default_simd_path();
  tbb::enumerable_thread_specific<Local> locals;
  std::uint64_t scan = 0;
  std::vector<std::array<float, 3>> ends;
  std::vector<std::uint8_t> is_hit;
  std::vector<std::uint64_t> hits;      // (block << 9 | leaf offset) << 24 | point index, sorted
  std::vector<std::uint16_t> hit_offset;  // per distinct hit voxel
  std::vector<float> hit_logit;           // eq. (19) mean, NaN without scores
  std::vector<detail::BlockHits> block_hits;  // per block of the merged marks
  std::vector<std::uint32_t> order;     // blocks in spatial order
  std::vector<OccLeaf*> new_occ;
  std::vector<TravLeaf*> new_trav;
};

namespace {

std::size_t prepare_rays(const std::vector<Eigen::Vector3d>& points, const MapConfig& config, ScanFrame& f,
                         VdbMap::Scratch& s) {
  const std::size_t n = points.size();
  const float* o = f.o;
  s.ends.resize(n);
  s.is_hit.resize(n);
  const float max_range_f = float(config.max_range);
  struct Box {
    Eigen::Vector3i lo, hi;
    std::size_t rays = 0;
  };
  const Eigen::Vector3i k0(f.ko[0], f.ko[1], f.ko[2]);
  const Box box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 2048), Box{k0, k0, 0},
      [&](const auto& r, Box b) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const float p[3] = {float(points[i].x()), float(points[i].y()), float(points[i].z())};
          float d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
          const double range = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
          auto& e = s.ends[i];
          s.is_hit[i] = 0;
          if (!std::isfinite(range) || range < config.min_range) {
            e = {o[0], o[1], o[2]};  // no ray, no hit
            continue;
          }
          ++b.rays;
          if (range <= config.max_range) {
            e = {p[0], p[1], p[2]};
            s.is_hit[i] = 1;
          } else {
            for (float& x : d) x /= float(range);
            for (int a = 0; a < 3; ++a) e[a] = o[a] + d[a] * max_range_f;
          }
          for (int a = 0; a < 3; ++a) {
            const int k = voxel_coordinate(e[a], f.inv);
            b.lo[a] = std::min(b.lo[a], k);
            b.hi[a] = std::max(b.hi[a], k);
          }
        }
        return b;
      },
      [](Box a, const Box& b) { return Box{a.lo.cwiseMin(b.lo), a.hi.cwiseMax(b.hi), a.rays + b.rays}; });
  // One block of margin for rounding at the ends.
  f.base = Eigen::Vector3i(floor8(box.lo.x()) - 8, floor8(box.lo.y()) - 8, floor8(box.lo.z()) - 8);
  f.blocks = Eigen::Vector3i((floor8(box.hi.x()) - f.base.x()) / 8 + 2, (floor8(box.hi.y()) - f.base.y()) / 8 + 2,
                             (floor8(box.hi.z()) - f.base.z()) / 8 + 2);
  if (double(f.blocks.x()) * f.blocks.y() * f.blocks.z() > double(1u << 31))
    throw Error("scan extent too large for the map's scratch blocks (lower max_range)", "integrate");
  return box.rays;
}

std::size_t cast_rays(const ScanFrame& f, std::uint64_t scan, VdbMap::Scratch& s) {
  const std::size_t n = s.ends.size();
  s.hits.resize(n);
  std::atomic<std::size_t> steps{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const auto& r) {
    VdbMap::Scratch::Local& local = s.locals.local();
    if (local.scan != scan) {
      local.marks.reset(f.base, f.blocks);
      local.scan = scan;
    }
    detail::BlockMarks& m = local.marks;
    detail::RayBatch& batch = local.batch;
    batch.clear();
    detail::RayStart ray;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (detail::ray_start(f.base, f.o, s.ends[i].data(), f.ko, f.res, f.inv, ray)) batch.push(ray);
      s.hits[i] = ~std::uint64_t(0);
      if (!s.is_hit[i]) continue;
      const int x = voxel_coordinate(s.ends[i][0], f.inv) - f.base.x(),
                y = voxel_coordinate(s.ends[i][1], f.inv) - f.base.y(),
                z = voxel_coordinate(s.ends[i][2], f.inv) - f.base.z();
      const std::uint64_t b = m.block_index(x, y, z);
      const std::uint64_t off = std::uint64_t(((x & 7) << 6) | ((y & 7) << 3) | (z & 7));
      s.hits[i] = (((b << 9) | off) << 24) | i;
    }
    steps += detail::walk_rays(m, batch, s.simd);
  });
  return steps.load();
}

detail::BlockMarks& merge_marks(const ScanFrame& f, std::uint64_t scan, VdbMap::Scratch& s) {
  detail::BlockMarks* master = nullptr;
  for (VdbMap::Scratch::Local& local : s.locals) {
    if (local.scan != scan) continue;
    if (!master) {
      master = &local.marks;
      continue;
    }
    auto& other = local.marks.blocks();
    const auto& ids = local.marks.ids();
    for (std::size_t j = 0; j < other.size(); ++j) {
      detail::Block& dst = master->block(ids[j]);
      for (int w = 0; w < 8; ++w) dst.free[w] |= other[j].free[w];
    }
  }
  if (!master) {  // an empty scan
    VdbMap::Scratch::Local& local = s.locals.local();
    local.marks.reset(f.base, f.blocks);
    local.scan = scan;
    master = &local.marks;
  }
  return *master;
}

void collect_hits(const std::vector<float>& logits, detail::BlockMarks& master, VdbMap::Scratch& s) {
  tbb::parallel_sort(s.hits.begin(), s.hits.end());
  while (!s.hits.empty() && s.hits.back() == ~std::uint64_t(0)) s.hits.pop_back();
  s.block_hits.assign(master.blocks().size(), detail::BlockHits{});
  s.hit_offset.clear();
  s.hit_logit.clear();
  for (std::size_t a = 0; a < s.hits.size();) {
    const std::uint64_t voxel = s.hits[a] >> 24;
    double sum = 0.0;
    std::size_t count = 0, b = a;
    for (; b < s.hits.size() && (s.hits[b] >> 24) == voxel; ++b) {
      const float l = logits.empty() ? NAN : logits[s.hits[b] & 0xFFFFFF];
      if (std::isfinite(l)) sum += l, ++count;
    }
    const auto u = std::uint32_t(s.hit_offset.size());
    const std::uint32_t j = master.index(std::uint32_t(voxel >> 9));  // a block no ray crossed is added
    if (j >= s.block_hits.size()) s.block_hits.resize(std::size_t(j) + 1);
    detail::BlockHits& blk = s.block_hits[j];
    if (blk.end == 0) blk.begin = u;
    blk.end = u + 1;
    const auto off = std::uint16_t(voxel & 511);
    blk.hit[off >> 6] |= std::uint64_t(1) << (off & 63);
    s.hit_offset.push_back(off);
    s.hit_logit.push_back(count ? float(sum / double(count)) : NAN);  // D4.4 eq. (19)
    a = b;
  }
  s.block_hits.resize(master.blocks().size());
}

std::vector<VoxelKey> touched_tiles(const ScanFrame& f, const detail::BlockMarks& m, const std::vector<std::uint32_t>& order) {
  std::vector<VoxelKey> t;
  for (std::uint32_t j : order) {  // x-major: runs of blocks share a tile
    const VoxelKey k = tile_of(f.base + m.block_origin(m.ids()[j]));
    if (t.empty() || t.back() != k) t.push_back(k);
  }
  const auto less = [](const VoxelKey& a, const VoxelKey& b) { return pack_key(a) < pack_key(b); };
  std::sort(t.begin(), t.end(), less);
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

}  // namespace

void VdbMap::set_simd(SimdPath path) { scratch_->simd = std::min(path, best_simd_path()); }
SimdPath VdbMap::simd() const { return scratch_->simd; }

IntegrationStats VdbMap::integrate(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                                   const std::vector<float>& logits) {
  const std::size_t n = points.size();
  if (!logits.empty() && logits.size() != n) throw Error("one traversability logit per point expected", "integrate");
  if (n >= (std::size_t(1) << 24)) throw Error("a scan holds at most 16.7M points", "integrate");
  Scratch& s = *scratch_;
  IntegrationStats stats;
  auto t = std::chrono::steady_clock::now();
  ScanFrame f;
  f.res = config_.voxel_size;
  f.inv = 1.0 / f.res;
  for (int a = 0; a < 3; ++a) f.o[a] = float(origin[a]), f.ko[a] = voxel_coordinate(f.o[a], f.inv);
  stats.points = prepare_rays(points, config_, f, s);
  const std::uint64_t scan = ++s.scan;
  stats.ray_steps = cast_rays(f, scan, s);
  stats.ms_rays = ms_since(t);
  detail::BlockMarks& master = merge_marks(f, scan, s);
  stats.ms_merge = ms_since(t);
  collect_hits(logits, master, s);
  stats.hit_voxels = s.hit_offset.size();
  stats.ms_hits = ms_since(t);
  master.spatial_order(s.order);
  if (window_) read_tiles(touched_tiles(f, master, s.order));  // before any update (window.cpp)
  // Apply: one update per marked voxel, hit beats miss; leaves found in parallel, new ones
  // linked into the trees afterwards (tree structure is only read in the parallel part).
  auto& blks = master.blocks();
  const auto& ids = master.ids();
  s.new_occ.assign(blks.size(), nullptr);
  s.new_trav.assign(blks.size(), nullptr);
  OccTree& occ = grids_->occupancy->tree();
  TravTree& trav = grids_->traversability->tree();
  const detail::OccupancyUpdate update{miss_, hit_, lo_, hi_};
  const float l0 = 0.0f;  // log-odds of the traversability prior p0 = 0.5 (§4.1)
  std::atomic<std::size_t> frees{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.order.size(), 64), [&](const auto& r) {
    std::size_t local_frees = 0;
    openvdb::tree::ValueAccessor<OccTree, false> occ_acc(occ);
    openvdb::tree::ValueAccessor<TravTree, false> trav_acc(trav);
    for (std::size_t jj = r.begin(); jj != r.end(); ++jj) {
      const std::uint32_t j = s.order[jj];
      const detail::Block& blk = blks[j];
      const detail::BlockHits& bh = s.block_hits[j];
      const Eigen::Vector3i c = f.base + master.block_origin(ids[j]);
      const openvdb::Coord coord(c.x(), c.y(), c.z());
      OccLeaf* leaf = occ_acc.probeLeaf(coord);
      if (!leaf) leaf = s.new_occ[j] = new OccLeaf(coord, 0, false);
      std::int16_t* v = leaf->buffer().data();
      auto& mask = leaf->getValueMask();
      std::uint64_t free[8];
      for (int w = 0; w < 8; ++w) {
        free[w] = blk.free[w] & ~bh.hit[w];
        mask.template getWord<std::uint64_t>(Index(w)) |= free[w] | bh.hit[w];
      }
      local_frees += detail::update_leaf(v, free, bh.hit, update, s.simd);
      TravLeaf* tleaf = nullptr;
      for (std::uint32_t u = bh.begin; u < bh.end; ++u) {
        const float l = s.hit_logit[u];
        if (!std::isfinite(l)) continue;
        if (!tleaf) tleaf = trav_acc.probeLeaf(coord);
        if (!tleaf) tleaf = s.new_trav[j] = new TravLeaf(coord, 0.0f, false);
        const openvdb::Index off = s.hit_offset[u];
        const float prev = tleaf->isValueOn(off) ? tleaf->getValue(off) : l0;
        tleaf->setValueOn(off, prev + l - l0);  // D4.4 eq. (18)
      }
    }
    frees += local_frees;
  });
  for (std::size_t j = 0; j < blks.size(); ++j) {
    if (s.new_occ[j]) occ.addLeaf(s.new_occ[j]), ++stats.new_leaves;
    if (s.new_trav[j]) trav.addLeaf(s.new_trav[j]);
  }
  stats.free_voxels = frees.load();
  stats.ms_apply = ms_since(t);
  return stats;
}

}  // namespace sylva::map
