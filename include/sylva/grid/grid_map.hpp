#pragma once
// A robot-centred rolling grid with named float layers, grid_map style (Fankhauser & Hutter
// 2016; ON §V-B). Cells sit on a fixed world lattice (cell (gx, gy) covers
// [gx, gx+1) x [gy, gy+1) times the resolution) and a cell's storage slot is (gx mod n, gy mod n):
// the storage is a circular buffer, so moving the window only clears the rows and columns
// that enter it and copies no data.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sylva::grid {

class GridMap {
 public:
  // n x n cells of `resolution` metres, centred at the origin until the first move.
  GridMap(double resolution, int n);

  // Adds a layer of n*n floats holding `empty` (what cells entering the window get); returns
  // its index. Throws sylva::Error if the name exists.
  int add_layer(const std::string& name, float empty);
  int layer(const std::string& name) const;  // throws sylva::Error if absent
  const std::vector<std::string>& layer_names() const { return names_; }
  std::vector<float>& data(int layer) { return data_[std::size_t(layer)]; }
  const std::vector<float>& data(int layer) const { return data_[std::size_t(layer)]; }

  // Recentres the window on the cell holding `xy` (world metres); cells leaving the window are
  // reset to their layer's empty value as they re-enter, everything else stays in place.
  void move_to(const Eigen::Vector2d& xy);

  double resolution() const { return resolution_; }
  int size() const { return n_; }
  // Lattice index of the window's lowest cell; the window is [origin, origin + n) on both axes.
  const Eigen::Vector2i& origin() const { return origin_; }
  Eigen::Vector2i lattice(const Eigen::Vector2d& xy) const;  // lattice cell of a world point
  bool contains(const Eigen::Vector2i& g) const {
    return g.x() >= origin_.x() && g.y() >= origin_.y() && g.x() < origin_.x() + n_ && g.y() < origin_.y() + n_;
  }
  std::size_t slot(const Eigen::Vector2i& g) const {
    return std::size_t(wrap(g.y())) * std::size_t(n_) + std::size_t(wrap(g.x()));
  }
  // Slot of window cell (i, j), i along x and j along y from the origin.
  std::size_t slot(int i, int j) const { return slot(Eigen::Vector2i(origin_.x() + i, origin_.y() + j)); }
  Eigen::Vector2d center(const Eigen::Vector2i& g) const { return (g.cast<double>().array() + 0.5).matrix() * resolution_; }

  // A map with only the named layers (same window, same slots): a snapshot for an observer.
  GridMap with_layers(const std::vector<std::string>& names) const;
  // Layer values in window order (row j = y, column i = x, from the origin): a copy for output.
  std::vector<float> unwrapped(int layer) const;

 private:
  int wrap(int v) const { return ((v % n_) + n_) % n_; }
  void clear_column(int gx);  // every slot of lattice column gx
  void clear_row(int gy);
  double resolution_;
  int n_;
  Eigen::Vector2i origin_;
  std::vector<std::string> names_;
  std::vector<float> empty_;
  std::vector<std::vector<float>> data_;
};

}  // namespace sylva::grid
