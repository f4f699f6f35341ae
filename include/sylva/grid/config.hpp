#pragma once
// Parameters of the semantic-geometric grid (Overcoming Nature §IV-B..F), one struct with
// defaults; `sylva grid --config F` overrides any of them (sylva/core/config.hpp).
#include <vector>

#include "sylva/core/classes.hpp"

namespace sylva::grid {

// Conventional elevation map, the baseline (elevation_mapping: Fankhauser et al. 2018).
struct ElevationMapConfig {
  // Height noise sigma = sigma_min + sigma_per_m * range (laser sensor model, metres).
  double sigma_min = 0.02, sigma_per_m = 0.002;
  double mahalanobis_threshold = 2.5;  // a measurement further off is a second height in the cell
  double multi_height_noise = 9e-7;    // m^2 added per ignored lower/higher measurement
  double min_variance = 1e-6, max_variance = 0.01;
  double max_height_above_base = 2.5;  // points higher above the base are cropped
  template <class V>
  void visit(V& v) {
    v("sigma_min", sigma_min); v("sigma_per_m", sigma_per_m); v("mahalanobis_threshold", mahalanobis_threshold);
    v("multi_height_noise", multi_height_noise); v("min_variance", min_variance); v("max_variance", max_variance);
    v("max_height_above_base", max_height_above_base);
  }
};

struct GridConfig {
  double resolution = 0.1;  // m per cell
  double length = 20.0;     // m, side of the square robot-centred window
  double min_range = 0.0;   // m, points closer to their sensor are ignored (max with the sensor's own)
  double max_range = 30.0;  // m
  // ON §IV-B: circular mean filter over the min-height layer.
  double ground_filter_radius = 0.5;  // m
  // Cells whose minimum is more than this above the lowest minimum within the filter radius are
  // left out of the mean (trunk / log / bush cells whose ground is hidden); 0: plain mean filter.
  double ground_max_step = 0.15;  // m
  // ON §IV-C: sectors relative to the smoothed ground.
  double obstacle_threshold = 0.05;  // m; below: ground sector
  double robot_height = 0.0;        // m; 0: the sequence's robot_height_m; above: sky sector
  double max_height = 3.0;          // m; points higher above the ground are ignored
  // ON §IV-D: class probabilities are clamped to [eps, 1 - eps] before the log-odds.
  double probability_clamp = 0.02;
  double class_log_odds_limit = 40.0;  // |L| bound, so a class can still take over
  // ON §IV-E: obstacle and sky occupancy log-odds.
  double p_hit = 0.85, p_miss = 0.47;
  // A step whose obstacle-sector returns are all of non-obstacle classes (camera): p_soft on top.
  double p_soft = 0.4;
  double log_odds_min = -2.0, log_odds_max = 6.0;
  double occupied_log_odds = 0.0;     // binary layers: L > this
  double min_obstacle_weight = 1.0;   // obstacle-class weight (sum of confidences) a cell needs in a scan to count as hit
  double min_sky_hits = 1.0;
  // Obstacle-sector returns without a class (outside the camera) in a cell that no class has
  // reached yet count as obstacle hits until the camera sees the cell.
  bool unknown_is_obstacle = true;
  double unknown_min_height = 0.08;  // m; in such cells only returns this high above the ground count
  // Free space (2.5-D, no voxel ray casting): a beam crossing a cell within the height band of its
  // last obstacle returns (above the ground sector), with no obstacle return in the cell this step,
  // is evidence p_free that the object has gone; a cell needs free_min_beams such beams (every
  // free_beam_stride-th return is walked) in one step. Static obstacle classes (not dynamic) keep
  // their evidence; a beam below a hanging branch clears nothing.
  bool free_space = true;
  double p_free = 0.4;
  int free_beam_stride = 12;
  double free_min_beams = 2;
  double free_margin = 0.05;  // m below the band's top
  // Shrubs count: the simulator's traversability truth has them as obstacles within robot height.
  std::vector<int> obstacle_classes = {id(SemanticClass::Shrub), id(SemanticClass::Stem), id(SemanticClass::Rock),
                                       id(SemanticClass::Deadwood), id(SemanticClass::Dynamic)};
  // ON §IV-F: ground classes whose cells take the smoothed ground in the merged map.
  std::vector<int> traversable_classes = {id(SemanticClass::Ground), id(SemanticClass::Grass)};
  double merge_tolerance = 0.03;  // m; elevation this close to the ground is kept
  double slope_threshold_deg = 45.0;  // steep cells (ON §VI-B)
  ElevationMapConfig elevation;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution); v("length", length); v("min_range", min_range); v("max_range", max_range);
    v("ground_filter_radius", ground_filter_radius);
    v("ground_max_step", ground_max_step); v("obstacle_threshold", obstacle_threshold);
    v("robot_height", robot_height); v("max_height", max_height); v("probability_clamp", probability_clamp);
    v("class_log_odds_limit", class_log_odds_limit); v("p_hit", p_hit); v("p_miss", p_miss); v("p_soft", p_soft);
    v("log_odds_min", log_odds_min); v("log_odds_max", log_odds_max); v("occupied_log_odds", occupied_log_odds);
    v("min_obstacle_weight", min_obstacle_weight); v("min_sky_hits", min_sky_hits);
    v("unknown_is_obstacle", unknown_is_obstacle); v("unknown_min_height", unknown_min_height);
    v("free_space", free_space); v("p_free", p_free); v("free_beam_stride", free_beam_stride);
    v("free_min_beams", free_min_beams); v("free_margin", free_margin);
    v("obstacle_classes", obstacle_classes); v("traversable_classes", traversable_classes);
    v("merge_tolerance", merge_tolerance); v("slope_threshold_deg", slope_threshold_deg); v("elevation", elevation);
  }
};

// Throws sylva::Error naming the first bad field.
void validate(const GridConfig& config);

}  // namespace sylva::grid
