#include "sylva/ros/result_bag.hpp"

#include "sylva/core/error.hpp"
#include "sylva/ros/pointcloud2.hpp"

namespace sylva::ros {
namespace {

Pose pose_of(const SE3& T) {
  const auto& q = T.so3().quaternion();
  const auto& t = T.translation();
  return {{t.x(), t.y(), t.z()}, {q.x(), q.y(), q.z(), q.w()}};
}

std::uint64_t ns_of(double t) { return std::uint64_t(std::max<std::int64_t>(0, to_nanoseconds(from_seconds(t)))); }

}  // namespace

GridMap to_grid_map(const GridLayers& g) {
  if (g.rows <= 0 || g.cols <= 0 || g.names.size() != g.layers.size())
    throw Error("grid has no cells or a layer without a name", "GridMap writer");
  GridMap m;
  m.header = {from_seconds(g.stamp), g.frame};
  m.resolution = g.resolution;
  m.length_x = g.cols * g.resolution;
  m.length_y = g.rows * g.resolution;
  m.pose.position = {g.origin_x + 0.5 * m.length_x, g.origin_y + 0.5 * m.length_y, 0.0};
  m.layers = g.names;
  // grid_map size: (cells along x, cells along y) = (cols, rows).
  const std::uint32_t nx = std::uint32_t(g.cols), ny = std::uint32_t(g.rows);
  for (std::size_t l = 0; l < g.layers.size(); ++l) {
    const auto& src = g.layers[l];
    if (src.size() != std::size_t(nx) * ny) throw Error("grid layer " + g.names[l] + " has the wrong size", "GridMap writer");
    Float32MultiArray a;
    a.dim = {{"column_index", ny, nx * ny}, {"row_index", nx, nx}};
    a.data.resize(src.size());
    for (std::uint32_t r = 0; r < ny; ++r)
      for (std::uint32_t c = 0; c < nx; ++c) {
        const std::uint32_t i = nx - 1 - c, j = ny - 1 - r;  // grid_map index of sylva cell (r, c)
        a.data[std::size_t(j) * nx + i] = src[std::size_t(r) * nx + c];
      }
    m.data.push_back(std::move(a));
  }
  return m;
}

ResultBag::ResultBag(const std::string& path, ResultBagOptions options)
    : opt_(std::move(options)), w_(path) {
  odom_ch_ = w_.add_ros2_topic(opt_.odometry_topic, Odometry::type);
  tf_ch_ = w_.add_ros2_topic("/tf", TFMessage::type);
  path_.header.frame_id = opt_.odom_frame;
}

void ResultBag::add_pose(double t, const SE3& T, const std::array<double, 36>* covariance) {
  Odometry o;
  o.header = {from_seconds(t), opt_.odom_frame};
  if (covariance) o.pose_covariance = *covariance;
  o.child_frame_id = opt_.base_frame;
  o.pose = pose_of(T);
  w_.write(odom_ch_, ns_of(t), encode(o));
  TFMessage tf;
  tf.transforms.push_back({o.header, opt_.base_frame, {o.pose.position, o.pose.orientation}});
  w_.write(tf_ch_, ns_of(t), encode(tf));
  path_.header.stamp = o.header.stamp;
  path_.poses.push_back({o.header, o.pose});
}

void ResultBag::add_traversability_cloud(const PointCloud& cloud, const std::string& frame) {
  if (cloud_ch_ < 0) cloud_ch_ = w_.add_ros2_topic(opt_.cloud_topic, PointCloud2::type);
  PointCloud2Options opt;
  opt.extras = {"traversability"};
  w_.write(std::uint16_t(cloud_ch_), ns_of(cloud.stamp), encode(to_point_cloud2(cloud, frame, opt)));
}

void ResultBag::add_grid(const GridLayers& grid) {
  if (grid_ch_ < 0) grid_ch_ = w_.add_ros2_topic(opt_.grid_topic, GridMap::type);
  w_.write(std::uint16_t(grid_ch_), ns_of(grid.stamp), encode(to_grid_map(grid)));
}

void ResultBag::close() {
  if (!path_.poses.empty()) {
    path_ch_ = w_.add_ros2_topic(opt_.path_topic, Path::type);
    w_.write(std::uint16_t(path_ch_), std::uint64_t(to_nanoseconds(path_.header.stamp)), encode(path_));
  }
  w_.close();
}

}  // namespace sylva::ros
