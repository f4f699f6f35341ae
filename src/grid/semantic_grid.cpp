#include "sylva/grid/semantic_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/core/log_odds.hpp"
#include "sylva/grid/layers.hpp"

namespace sylva::grid {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::uint32_t kOutside = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint16_t kNoSemantics = 0xFFFF;
float logit(double p) { return float(log_odds(p)); }
}  // namespace

void validate(const GridConfig& c) {
  auto bad = [](const char* f) { throw Error("invalid grid config value", f); };
  if (!(c.resolution > 0)) bad("resolution");
  if (!(c.length >= 2 * c.resolution) || c.length / c.resolution > 20000) bad("length");
  if (!(c.ground_filter_radius >= 0)) bad("ground_filter_radius");
  if (!(c.robot_height >= 0)) bad("robot_height");
  if (!(c.max_height > c.obstacle_threshold)) bad("max_height");
  if (!(c.probability_clamp > 0 && c.probability_clamp < 0.5)) bad("probability_clamp");
  if (!(c.p_hit > 0.5 && c.p_hit < 1)) bad("p_hit");
  if (!(c.p_miss > 0 && c.p_miss < 0.5)) bad("p_miss");
  if (!(c.p_soft > 0 && c.p_soft <= 0.5)) bad("p_soft");
  if (!(c.log_odds_min < c.log_odds_max)) bad("log_odds_min");
  if (!(c.p_free > 0 && c.p_free < 0.5)) bad("p_free");
  if (!(c.free_beam_stride >= 1)) bad("free_beam_stride");
  if (!(c.free_min_beams >= 1)) bad("free_min_beams");
  for (int k : c.obstacle_classes)
    if (k < 0 || k >= kNumClasses) bad("obstacle_classes");
  for (int k : c.traversable_classes)
    if (k < 0 || k >= kNumClasses) bad("traversable_classes");
  if (!(c.elevation.sigma_min > 0)) bad("elevation.sigma_min");
}

SemanticGrid::SemanticGrid(const GridConfig& config, double robot_height)
    : config_(config),
      robot_height_(robot_height > 0 ? robot_height : config.robot_height),
      log_odds_{logit(config.p_hit), logit(config.p_miss), logit(config.p_free), logit(config.p_soft),
                float(config.log_odds_min), float(config.log_odds_max), float(config.occupied_log_odds)},
      map_(config.resolution, int(std::lround(config.length / config.resolution))) {
  validate(config_);
  if (!(robot_height_ > config_.obstacle_threshold && robot_height_ < config_.max_height))
    throw Error("grid robot height must lie between obstacle_threshold and max_height", std::to_string(robot_height_));
  ground_min_ = map_.add_layer(layer::kGroundMin, kNaN);
  ground_min_all_ = map_.add_layer(layer::kGroundMinAll, kNaN);
  ground_floor_ = map_.add_layer("ground_floor", kNaN);
  ground_ = map_.add_layer(layer::kGround, kNaN);
  ground_class_ = map_.add_layer(layer::kGroundClass, kNaN);
  obstacle_class_ = map_.add_layer(layer::kObstacleClass, kNaN);
  obstacle_log_odds_ = map_.add_layer(layer::kObstacleLogOdds, kNaN);
  sky_log_odds_ = map_.add_layer(layer::kSkyLogOdds, kNaN);
  obstacle_ = map_.add_layer(layer::kObstacle, kNaN);
  sky_ = map_.add_layer(layer::kSky, kNaN);
  clearance_ = map_.add_layer(layer::kClearance, kNaN);
  obstacle_bottom_ = map_.add_layer(layer::kObstacleBottom, kNaN);
  obstacle_top_ = map_.add_layer(layer::kObstacleTop, kNaN);
  provisional_ = map_.add_layer(layer::kObstacleProvisional, kNaN);
  elevation_ = map_.add_layer(layer::kElevation, kNaN);
  elevation_variance_ = map_.add_layer(layer::kElevationVariance, kNaN);
  elevation_scan_ = map_.add_layer("elevation_scan", kNaN);
  merged_ = map_.add_layer(layer::kMerged, kNaN);
  slope_elevation_ = map_.add_layer(layer::kSlopeElevation, kNaN);
  slope_merged_ = map_.add_layer(layer::kSlopeMerged, kNaN);
  for (int c = 0; c < kNumClasses; ++c) {
    ground_class_layers_.push_back(map_.add_layer(std::string("log_odds_ground_") + class_name(std::uint16_t(c)), 0.f));
    obstacle_class_layers_.push_back(map_.add_layer(std::string("log_odds_obstacle_") + class_name(std::uint16_t(c)), 0.f));
  }
  is_obstacle_class_.assign(kNumClasses, false);
  is_traversable_class_.assign(kNumClasses, false);
  for (int k : config_.obstacle_classes) is_obstacle_class_[std::size_t(k)] = true;
  is_static_obstacle_class_ = is_obstacle_class_;
  is_static_obstacle_class_[id(SemanticClass::Dynamic)] = false;  // a walking person moves on: free space clears it
  for (int k : config_.traversable_classes) is_traversable_class_[std::size_t(k)] = true;
  const std::size_t cells = std::size_t(map_.size()) * std::size_t(map_.size());
  ground_class_hits_.assign(cells * kNumClasses, 0.f);
  obstacle_class_hits_.assign(cells * kNumClasses, 0.f);
  obstacle_weight_.assign(cells, 0.f);
  soft_weight_.assign(cells, 0.f);
  unclassed_hits_.assign(cells, 0.f);
  unclassed_high_hits_.assign(cells, 0.f);
  sky_hits_.assign(cells, 0.f);
  band_crossings_.assign(cells, 0.f);
  obstacle_low_z_.assign(cells, kNaN);
  obstacle_high_z_.assign(cells, kNaN);
  low_returns_.assign(cells, 0.f);
  is_touched_.assign(cells, 0);
}

void SemanticGrid::integrate(const PointCloud& cloud, const Eigen::Vector3d& origin) {
  cloud.check_consistent("semantic grid input");
  const ExtraField* conf = cloud.extra("confidence");
  const double min_r2 = config_.min_range * config_.min_range, max_r2 = config_.max_range * config_.max_range;
  const ElevationMapConfig& e = config_.elevation;
  hits_.reserve(hits_.size() + cloud.size());
  const std::uint16_t origin_index = std::uint16_t(origins_.size());
  origins_.push_back(origin);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.xyz[i];
    const double r2 = (p - origin).squaredNorm();
    if (!(r2 >= min_r2 && r2 <= max_r2)) continue;  // also drops NaN
    const double sigma = e.sigma_min + e.sigma_per_m * std::sqrt(r2);  // range-dependent noise
    Hit h;
    h.x = p.x(), h.y = p.y(), h.z = float(p.z());
    h.variance = float(std::clamp(sigma * sigma, e.min_variance, e.max_variance));
    // kNoSemantics: the cloud has no labels at all (geometry only); class 0 (unknown, e.g. outside the
    // camera) adds no class hit and no obstacle hit.
    h.label = !cloud.has_label() ? kNoSemantics : (cloud.label[i] < kNumClasses ? cloud.label[i] : std::uint16_t(0));
    h.weight = conf ? float(std::clamp(conf->values[i], 0.0, 1.0)) : 1.f;
    h.origin = origin_index;
    hits_.push_back(h);
  }
}

void SemanticGrid::update(const Eigen::Vector3d& base) {
  map_.move_to(base.head<2>());
  bin_hits(base.z());     // ON §IV-B
  estimate_ground();      // ON §IV-B
  count_sector_hits();    // ON §IV-C
  if (config_.free_space) carve();
  hits_.clear();
  origins_.clear();
  // ON §IV-D class layers, §IV-E obstacle and sky layers, in the cells this step reached.
  float* ground_class_log_odds[kNumClasses];
  float* obstacle_class_log_odds[kNumClasses];
  for (int c = 0; c < kNumClasses; ++c) {
    ground_class_log_odds[c] = map_.data(ground_class_layers_[std::size_t(c)]).data();
    obstacle_class_log_odds[c] = map_.data(obstacle_class_layers_[std::size_t(c)]).data();
  }
  for (const std::uint32_t s : touched_cells_) {
    update_class_layers(s, ground_class_log_odds, obstacle_class_log_odds);
    update_obstacle(s);
    update_sky(s);
    reset_cell(s);
  }
  // ON §IV-F: merged map, then slopes of both elevation maps.
  const std::size_t cells = map_.data(elevation_).size();
  for (std::size_t s = 0; s < cells; ++s) merge_cell(s);
  slope_filter(map_, elevation_, slope_elevation_);
  slope_filter(map_, merged_, slope_merged_);
  ++steps_;
}

// ON §IV-B: h+ = min(h-, h(q)) per cell; the baseline elevation map fuses the same points. Points
// of rigid obstacle classes (and canopy) do not feed the ground: a log or trunk cell whose ground
// is hidden takes its neighbours' ground in the filter instead of its own top (docs/DECISIONS.md).
void SemanticGrid::bin_hits(double base_z) {
  const float scan = float(steps_ % (1u << 24));
  std::vector<float>& lowest = map_.data(ground_min_);
  std::vector<float>& lowest_any = map_.data(ground_min_all_);
  std::vector<float>& elevation = map_.data(elevation_);
  std::vector<float>& variance = map_.data(elevation_variance_);
  std::vector<float>& elevation_scan = map_.data(elevation_scan_);
  const float elevation_max = float(base_z + config_.elevation.max_height_above_base);
  hit_slots_.assign(hits_.size(), kOutside);
  touched_cells_.clear();
  for (std::size_t k = 0; k < hits_.size(); ++k) {
    const Hit& h = hits_[k];
    const Eigen::Vector2i g = map_.lattice(Eigen::Vector2d(h.x, h.y));
    if (!map_.contains(g)) continue;
    const std::size_t s = map_.slot(g);
    hit_slots_[k] = std::uint32_t(s);
    if (!(lowest_any[s] <= h.z)) lowest_any[s] = h.z;
    if (!excluded_from_ground(h.label) && !(lowest[s] <= h.z)) lowest[s] = h.z;
    if (h.z <= elevation_max)
      fuse_height(elevation[s], variance[s], elevation_scan[s], h.z, h.variance, scan, config_.elevation);
    touch(s);
  }
}

// ON §IV-B: the mean-radius filter over the lowest returns smooths them into the ground layer.
void SemanticGrid::estimate_ground() {
  if (config_.ground_max_step > 0) {  // cells far above their neighbourhood's minimum are not ground
    circular_min_filter(map_, ground_min_, ground_floor_, config_.ground_filter_radius);
    reject_above(map_, ground_min_, ground_floor_, ground_floor_, config_.ground_max_step);
    circular_mean_filter(map_, ground_floor_, ground_, config_.ground_filter_radius, ground_min_all_);
  } else {
    circular_mean_filter(map_, ground_min_, ground_, config_.ground_filter_radius, ground_min_all_);
  }
  // Nothing returns from below the ground, so a cell's lowest return bounds its ground: the mean
  // filter must not lift it above that (next to a low log, whose top cells raise the mean, the
  // log's own returns would fall under unknown_min_height).
  const std::vector<float>& lowest = map_.data(ground_min_);
  std::vector<float>& ground = map_.data(ground_);
  for (std::size_t s = 0; s < ground.size(); ++s)
    if (lowest[s] < ground[s]) ground[s] = lowest[s];
}

// ON §IV-C: each hit's sector relative to the smoothed ground, counted per cell for this step:
// class hits of the ground and obstacle sectors (§IV-D), obstacle evidence and sky hits (§IV-E).
void SemanticGrid::count_sector_hits() {
  const std::vector<float>& ground = map_.data(ground_);
  for (std::size_t k = 0; k < hits_.size(); ++k) {
    if (hit_slots_[k] == kOutside) continue;
    const Hit& h = hits_[k];
    const std::size_t s = hit_slots_[k];
    const Sector sec = sector_of(double(h.z) - ground[s], config_.obstacle_threshold, robot_height_, config_.max_height);
    const bool labelled = h.label != kNoSemantics && h.label != 0;
    if (sec == Sector::Ground || sec == Sector::Obstacle) low_returns_[s] += 1.f;
    if (sec == Sector::Ground) {
      if (labelled) ground_class_hits_[s * kNumClasses + h.label] += h.weight;
    } else if (sec == Sector::Obstacle) {
      if (!(obstacle_low_z_[s] <= h.z)) obstacle_low_z_[s] = h.z;
      if (!(obstacle_high_z_[s] >= h.z)) obstacle_high_z_[s] = h.z;
      if (labelled) obstacle_class_hits_[s * kNumClasses + h.label] += h.weight;
      if (h.label == kNoSemantics) obstacle_weight_[s] += 1.f;
      else if (labelled && is_obstacle_class_[h.label]) obstacle_weight_[s] += h.weight;
      else if (labelled) soft_weight_[s] += h.weight;  // the camera says: not rigid
      else {  // outside the camera: the class layer decides
        unclassed_hits_[s] += 1.f;
        if (h.z - ground[s] >= config_.unknown_min_height) unclassed_high_hits_[s] += 1.f;
      }
    } else if (sec == Sector::Sky) {
      sky_hits_[s] += 1.f;  // geometry only
    }
  }
}

// ON §IV-D: this step's class hits n_c of each sector fused into its log-odds class layers; the
// cell's class is the argmax.
void SemanticGrid::update_class_layers(std::size_t s, float* const* ground_class_log_odds,
                                       float* const* obstacle_class_log_odds) {
  const float* ground_hits = &ground_class_hits_[s * kNumClasses];
  const float* obstacle_hits = &obstacle_class_hits_[s * kNumClasses];
  float ground_total = 0, obstacle_total = 0;
  for (int c = 0; c < kNumClasses; ++c) ground_total += ground_hits[c], obstacle_total += obstacle_hits[c];
  const double eps = config_.probability_clamp, limit = config_.class_log_odds_limit;
  if (ground_total > 0) {
    accumulate_class_log_odds(ground_class_log_odds, s, ground_hits, kNumClasses, eps, limit);
    map_.data(ground_class_)[s] = float(argmax_class(ground_class_log_odds, s, kNumClasses));
  }
  if (obstacle_total > 0) {
    accumulate_class_log_odds(obstacle_class_log_odds, s, obstacle_hits, kNumClasses, eps, limit);
    map_.data(obstacle_class_)[s] = float(argmax_class(obstacle_class_log_odds, s, kNumClasses));
  }
}

// ON §IV-E: LiDAR returns of this step combined with the obstacle-sector class layer: returns
// without a class of their own count when the cell's accumulated class is an obstacle class.
// A cell no class has reached yet counts them too with unknown_is_obstacle (conservative).
void SemanticGrid::update_obstacle(std::size_t s) {
  const float cls = map_.data(obstacle_class_)[s];
  float& log_odds = map_.data(obstacle_log_odds_)[s];
  float& provisional = map_.data(provisional_)[s];
  const bool confirmed = obstacle_weight_[s] > 0.f;  // a return of an obstacle class, or geometry only
  if (std::isnan(cls))
    obstacle_weight_[s] += config_.unknown_is_obstacle ? unclassed_high_hits_[s] : 0.f;
  else if (is_obstacle_class_[std::size_t(cls)])
    obstacle_weight_[s] += unclassed_hits_[s];
  const bool hit = obstacle_weight_[s] >= float(config_.min_obstacle_weight);
  // Evidence from class-less returns only (before the camera saw the cell) is provisional.
  if (hit) provisional = confirmed ? 0.f : (std::isnan(provisional) ? 1.f : provisional);
  // A step whose obstacle-sector returns the camera classed only as non-obstacle classes (leaves,
  // tall grass) is evidence against a provisional obstacle, stronger than p_miss: it clears what
  // class-less returns had raised (p_hit(i, j) per cell). Not against classed evidence: a class
  // source that labels every point (the network) calls a trunk grass now and then.
  const bool soft = !hit && provisional == 1.f && soft_weight_[s] >= float(config_.min_obstacle_weight);
  // "p_miss for every cell" (ON §IV-E): every cell with a return below robot height this step; a
  // cell seen only above (a trunk's crown part at range) says nothing about its obstacle sector.
  const LogOdds& l = log_odds_;
  if (low_returns_[s] > 0 || hit)
    log_odds = occupancy_update(std::isnan(log_odds) ? 0.f : log_odds, hit, l.hit, l.miss + (soft ? l.soft : 0.f),
                                l.min, l.max);
  clear_obstacle(s, hit);
  map_.data(obstacle_)[s] = log_odds > l.occupied ? 1.f : 0.f;
}

// Free space from the beams (carve()) and a ground that has dropped clear what an obstacle's
// evidence no longer supports; the band of heights the obstacle spans is kept for the beams.
void SemanticGrid::clear_obstacle(std::size_t s, bool hit) {
  const float cls = map_.data(obstacle_class_)[s], ground = map_.data(ground_)[s];
  float& log_odds = map_.data(obstacle_log_odds_)[s];
  float& provisional = map_.data(provisional_)[s];
  float& bottom = map_.data(obstacle_bottom_)[s];
  float& top = map_.data(obstacle_top_)[s];
  float& clearance = map_.data(clearance_)[s];
  // Beams clear placeholders of class-less returns and things that moved away; cells whose class
  // is a static obstacle class keep their evidence.
  const bool static_obstacle = !std::isnan(cls) && is_static_obstacle_class_[std::size_t(cls)];
  const bool free = band_crossings_[s] >= float(config_.free_min_beams) && !hit;
  if (free && !static_obstacle && !std::isnan(log_odds)) log_odds = std::max(log_odds_.min, log_odds + log_odds_.free);
  // Obstacle evidence whose returns all lie above robot height over today's ground was measured
  // against a ground that has since dropped (at the start the ground is inside the LiDAR's blind
  // ring, so leaves overhead were the lowest returns): an overhang, not an obstacle.
  const bool lifted = !hit && !static_obstacle && !std::isnan(bottom) && !std::isnan(ground) &&
                      double(bottom) - double(ground) >= robot_height_;
  if (lifted) log_odds = log_odds_.min, bottom = top = provisional = kNaN;
  // The band is what the object's returns spanned since the cell was last free (one step can see
  // only an arm's return; the union keeps the whole body's height for the beams to cross).
  if (free) {
    clearance = 1.f, provisional = kNaN;
  } else if (hit) {
    const bool fresh = clearance != 0.f || std::isnan(bottom);
    bottom = fresh ? obstacle_low_z_[s] : std::min(bottom, obstacle_low_z_[s]);
    top = fresh ? obstacle_high_z_[s] : std::max(top, obstacle_high_z_[s]);
    clearance = 0.f;
  }
}

// ON §IV-E: the sky layer from geometry alone, updated in every cell with a return below
// max_height this step.
void SemanticGrid::update_sky(std::size_t s) {
  float& log_odds = map_.data(sky_log_odds_)[s];
  const bool hit = sky_hits_[s] >= float(config_.min_sky_hits);
  const LogOdds& l = log_odds_;
  if (low_returns_[s] + sky_hits_[s] > 0)
    log_odds = occupancy_update(std::isnan(log_odds) ? 0.f : log_odds, hit, l.hit, l.miss, l.min, l.max);
  map_.data(sky_)[s] = log_odds > l.occupied ? 1.f : 0.f;
}

// This step's per-cell accumulators back to empty for the next step.
void SemanticGrid::reset_cell(std::size_t s) {
  std::fill_n(&ground_class_hits_[s * kNumClasses], kNumClasses, 0.f);
  std::fill_n(&obstacle_class_hits_[s * kNumClasses], kNumClasses, 0.f);
  band_crossings_[s] = 0.f, obstacle_low_z_[s] = obstacle_high_z_[s] = kNaN;
  obstacle_weight_[s] = soft_weight_[s] = sky_hits_[s] = low_returns_[s] = unclassed_hits_[s] =
      unclassed_high_hits_[s] = 0.f;
  is_touched_[s] = 0;
}

void SemanticGrid::touch(std::size_t s) {
  if (!is_touched_[s]) is_touched_[s] = 1, touched_cells_.push_back(std::uint32_t(s));
}

// Free space from the beams (2.5-D, no voxels): a beam that crossed a cell within the height band
// its last obstacle returns spanned, without returning there, says that object has gone (a person
// walked on). Every free_beam_stride-th return is walked, 2-D DDA from its sensor origin.
void SemanticGrid::carve() {
  const double res = map_.resolution();
  const std::vector<float>& ground = map_.data(ground_);
  const std::vector<float>& bottom = map_.data(obstacle_bottom_);
  const std::vector<float>& top = map_.data(obstacle_top_);
  const int stride = config_.free_beam_stride;  // >= 1 (validate)
  for (std::size_t k = 0; k < hits_.size(); k += std::size_t(stride)) {
    if (hit_slots_[k] == kOutside) continue;
    const Hit& h = hits_[k];
    const Eigen::Vector3d& o = origins_[h.origin];
    const double x0 = o.x() / res, y0 = o.y() / res, x1 = h.x / res, y1 = h.y / res;
    int gx = int(std::floor(x0)), gy = int(std::floor(y0));
    const int ex = int(std::floor(x1)), ey = int(std::floor(y1));
    const double dx = x1 - x0, dy = y1 - y0;
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double tdx = dx != 0 ? std::abs(1.0 / dx) : 1e30, tdy = dy != 0 ? std::abs(1.0 / dy) : 1e30;
    double tx = dx != 0 ? (dx > 0 ? (gx + 1 - x0) : (x0 - gx)) * tdx : 1e30;
    double ty = dy != 0 ? (dy > 0 ? (gy + 1 - y0) : (y0 - gy)) * tdy : 1e30;
    double t_in = 0.0;
    for (int step = 0; step < 4096 && !(gx == ex && gy == ey); ++step) {
      const double t_out = std::min(std::min(tx, ty), 1.0);
      const Eigen::Vector2i g(gx, gy);
      if (map_.contains(g)) {
        const std::size_t s = map_.slot(g);
        const float gr = ground[s], low = bottom[s], high = top[s];
        const double z = o.z() + 0.5 * (t_in + t_out) * (double(h.z) - o.z());
        // Within the band the cell's last obstacle returns spanned (a beam below a hanging branch
        // does not clear it), above the ground sector.
        if (!std::isnan(gr) && !std::isnan(low) && z > gr + config_.obstacle_threshold && z >= double(low) &&
            z < double(high) - config_.free_margin) {
          touch(s);
          band_crossings_[s] += 1.f;
        }
      }
      t_in = t_out;
      if (tx < ty) tx += tdx, gx += sx;
      else ty += tdy, gy += sy;
    }
  }
}

// ON §IV-F, Fig. 3: rigid obstacles keep the elevation map; overhangs above the robot (sky) and
// traversable classes (vegetation raising the elevation map) take the smoothed ground.
void SemanticGrid::merge_cell(std::size_t s) {
  const float e = map_.data(elevation_)[s], g = map_.data(ground_)[s];
  float& m = map_.data(merged_)[s];
  m = e;
  if (std::isnan(e) || std::isnan(g) || map_.data(obstacle_)[s] == 1.f) return;
  const float gc = map_.data(ground_class_)[s], oc = map_.data(obstacle_class_)[s];
  // An elevation surface higher than the robot above the ground is an overhang (the sky rule with the
  // elevation map as evidence): it covers branches seen while their ground was not (inside the
  // LiDAR's blind ring at the start), which were then their cell's lowest return, so ground sector.
  const bool overhang = e > g + float(robot_height_);
  // Beams crossed the band of the cell's last obstacle returns and found nothing (carve()): what
  // raised the elevation map there has gone.
  const bool gone = map_.data(clearance_)[s] == 1.f;
  const bool traversable = overhang || gone || map_.data(sky_)[s] == 1.f ||
                           (!std::isnan(gc) && is_traversable_class_[std::size_t(gc)]) ||
                           (!std::isnan(oc) && is_traversable_class_[std::size_t(oc)]);
  if (traversable && e > g + float(config_.merge_tolerance)) m = g;
}

}  // namespace sylva::grid
