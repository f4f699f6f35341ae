#include "sylva/grid/grid_map.hpp"

#include <algorithm>
#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva::grid {

GridMap::GridMap(double resolution, int n) : resolution_(resolution), n_(n), origin_(-n / 2, -n / 2) {
  if (!(resolution > 0) || n <= 0) throw Error("grid needs a positive resolution and size");
}

int GridMap::add_layer(const std::string& name, float empty) {
  if (std::find(names_.begin(), names_.end(), name) != names_.end()) throw Error("grid layer exists", name);
  names_.push_back(name);
  empty_.push_back(empty);
  data_.emplace_back(std::size_t(n_) * std::size_t(n_), empty);
  return int(names_.size()) - 1;
}

GridMap GridMap::with_layers(const std::vector<std::string>& names) const {
  GridMap m(resolution_, n_);
  m.origin_ = origin_;
  for (const std::string& name : names) {
    const int l = layer(name);
    m.names_.push_back(name);
    m.empty_.push_back(empty_[std::size_t(l)]);
    m.data_.push_back(data_[std::size_t(l)]);
  }
  return m;
}

int GridMap::layer(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw Error("no such grid layer", name);
  return int(it - names_.begin());
}

Eigen::Vector2i GridMap::lattice(const Eigen::Vector2d& xy) const {
  return Eigen::Vector2i(int(std::floor(xy.x() / resolution_)), int(std::floor(xy.y() / resolution_)));
}

void GridMap::clear_column(int gx) {
  const std::size_t i = std::size_t(wrap(gx));
  for (std::size_t l = 0; l < data_.size(); ++l)
    for (std::size_t j = 0; j < std::size_t(n_); ++j) data_[l][j * std::size_t(n_) + i] = empty_[l];
}

void GridMap::clear_row(int gy) {
  const std::size_t j = std::size_t(wrap(gy));
  for (std::size_t l = 0; l < data_.size(); ++l)
    std::fill_n(data_[l].begin() + std::ptrdiff_t(j * std::size_t(n_)), n_, empty_[l]);
}

void GridMap::move_to(const Eigen::Vector2d& xy) {
  const Eigen::Vector2i target = lattice(xy) - Eigen::Vector2i(n_ / 2, n_ / 2);
  const Eigen::Vector2i d = target - origin_;
  if (d.isZero()) return;
  if (std::abs(d.x()) >= n_ || std::abs(d.y()) >= n_) {
    for (std::size_t l = 0; l < data_.size(); ++l) std::fill(data_[l].begin(), data_[l].end(), empty_[l]);
    origin_ = target;
    return;
  }
  // Columns / rows entering the window reuse the slots of those leaving it.
  for (int k = 0; k < std::abs(d.x()); ++k) clear_column(d.x() > 0 ? origin_.x() + n_ + k : origin_.x() - 1 - k);
  for (int k = 0; k < std::abs(d.y()); ++k) clear_row(d.y() > 0 ? origin_.y() + n_ + k : origin_.y() - 1 - k);
  origin_ = target;
}

std::vector<float> GridMap::unwrapped(int layer) const {
  std::vector<float> out(std::size_t(n_) * std::size_t(n_));
  const std::vector<float>& d = data(layer);
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) out[std::size_t(j) * std::size_t(n_) + std::size_t(i)] = d[slot(i, j)];
  return out;
}

}  // namespace sylva::grid
