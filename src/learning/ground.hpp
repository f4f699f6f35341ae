#pragma once
// Local ground estimate of one scan for the network's mounting-independent height feature (D4.4 §3
// input; issue 20): the scan's own lowest returns in 1 m cells of the base frame's x-y plane, turned
// into a slope-limited lower envelope, so that a trunk or bush cell whose ground is hidden takes its
// ground from the neighbouring cells. Nothing here depends on the sensor's height or beam count.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace sylva::learning {

struct GroundConfig {
  float cell = 1.0f;      // m
  float slope = 1.0f;     // envelope slope (rise per metre): ground can climb 45 deg between cells
  float half_extent = 64.0f;  // m around the sensor; points farther out clamp to the border cells
};

class GroundEstimate {
 public:
  // points: base frame; use[i] == 0 leaves point i out (outside the range gate). The sensor's
  // position (base frame) centres the grid.
  void build(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint8_t>& use,
             const Eigen::Vector3f& sensor, const GroundConfig& cfg = {});
  // Ground height under (x, y): bilinear between cell centres.
  float at(float x, float y) const;

 private:
  void envelope();
  int n_ = 0;
  float x0_ = 0, y0_ = 0, inv_ = 1, cell_ = 1, slope_ = 1;
  std::vector<float> lo1_, lo2_, g_;  // lowest and second-lowest z per cell, the envelope
};

}  // namespace sylva::learning
