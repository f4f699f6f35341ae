#include "sylva/sim/scene.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <embree3/rtcore.h>

#include "sylva/core/error.hpp"

namespace sylva::sim {

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;    // static geometry, built once
  RTCScene dynamic = nullptr;  // people instances only: re-committed per time, cheap
  // Class of every primitive, per Embree geometry id (instances: the person's geometry).
  std::vector<std::vector<std::uint16_t>> labels;
  struct Person {
    unsigned instance_id;
    RTCGeometry instance;
    RTCScene local;
    std::vector<std::uint16_t> labels;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // current instance rotation
  };
  std::vector<Person> people;

  ~Impl() {
    for (auto& p : people) rtcReleaseScene(p.local);
    if (dynamic) rtcReleaseScene(dynamic);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

[[noreturn]] void embree_fail(RTCDevice device, const char* what) {
  throw Error(std::string("Embree: ") + what + " (error " + std::to_string(int(rtcGetDeviceError(device))) + ")");
}

unsigned attach(RTCDevice device, RTCScene scene, RTCGeometry g) {
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) embree_fail(device, "attaching geometry");
  return id;
}

// Independent capped cones: two vertices per segment, index = first vertex.
std::pair<unsigned, std::vector<std::uint16_t>> add_cones(RTCDevice device, RTCScene scene,
                                                          const std::vector<Cone>& cones) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 2 * cones.size()));
  auto* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned), cones.size()));
  auto* flags = static_cast<std::uint8_t*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_FLAGS, 0, RTC_FORMAT_UCHAR, 1, cones.size()));
  std::vector<std::uint16_t> labels(cones.size());
  for (std::size_t i = 0; i < cones.size(); ++i) {
    const Cone& c = cones[i];
    float* a = v + 8 * i;
    a[0] = c.p0.x(), a[1] = c.p0.y(), a[2] = c.p0.z(), a[3] = c.r0;
    a[4] = c.p1.x(), a[5] = c.p1.y(), a[6] = c.p1.z(), a[7] = c.r1;
    idx[i] = static_cast<unsigned>(2 * i);
    flags[i] = 0;  // no neighbours: each segment is a closed capped cone
    labels[i] = c.label;
  }
  return {attach(device, scene, g), std::move(labels)};
}

template <class T>
std::pair<unsigned, std::vector<std::uint16_t>> add_points(RTCDevice device, RTCScene scene,
                                                           const std::vector<T>& points, bool oriented) {
  RTCGeometry g =
      rtcNewGeometry(device, oriented ? RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT : RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), points.size()));
  float* n = nullptr;
  if (oriented)
    n = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), points.size()));
  std::vector<std::uint16_t> labels(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const T& p = points[i];
    v[4 * i + 0] = p.center.x(), v[4 * i + 1] = p.center.y(), v[4 * i + 2] = p.center.z(), v[4 * i + 3] = p.radius;
    if constexpr (std::is_same_v<T, Disc>) {
      const Eigen::Vector3f nn = p.normal.normalized();
      n[3 * i + 0] = nn.x(), n[3 * i + 1] = nn.y(), n[3 * i + 2] = nn.z();
    }
    labels[i] = p.label;
  }
  return {attach(device, scene, g), std::move(labels)};
}

std::pair<unsigned, std::vector<std::uint16_t>> add_mesh(RTCDevice device, RTCScene scene,
                                                         const std::vector<Eigen::Vector3f>& vertices,
                                                         const std::vector<Eigen::Vector3i>& triangles,
                                                         const std::vector<std::uint16_t>& labels) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* t = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  for (std::size_t i = 0; i < vertices.size(); ++i)
    v[3 * i] = vertices[i].x(), v[3 * i + 1] = vertices[i].y(), v[3 * i + 2] = vertices[i].z();
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(triangles[i][k]);
  return {attach(device, scene, g), labels};
}

void put(std::vector<std::vector<std::uint16_t>>& table, unsigned id, std::vector<std::uint16_t> labels) {
  if (table.size() <= id) table.resize(id + 1);
  table[id] = std::move(labels);
}

}  // namespace

Scene::Scene(const World& world) : world_(world), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  // Default threading: "threads=1" would install a process-wide TBB limit of one thread.
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw Error("Embree: cannot create device");
  m.scene = rtcNewScene(m.device);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  // Watertight terrain: without it rays slip between adjacent heightfield triangles.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);

  // Terrain: two triangles per heightfield cell, class ground.
  const Heightfield& hf = world.terrain;
  if (hf.nx >= 2 && hf.ny >= 2) {
    std::vector<Eigen::Vector3f> verts(static_cast<std::size_t>(hf.nx) * hf.ny);
    for (int iy = 0; iy < hf.ny; ++iy)
      for (int ix = 0; ix < hf.nx; ++ix)
        verts[iy * hf.nx + ix] = {float(hf.origin.x() + ix * hf.cell), float(hf.origin.y() + iy * hf.cell),
                                  hf.z[iy * hf.nx + ix]};
    std::vector<Eigen::Vector3i> tris;
    tris.reserve(2 * std::size_t(hf.nx - 1) * (hf.ny - 1));
    for (int iy = 0; iy + 1 < hf.ny; ++iy)
      for (int ix = 0; ix + 1 < hf.nx; ++ix) {
        const int a = iy * hf.nx + ix, b = a + 1, c = a + hf.nx, d = c + 1;
        tris.emplace_back(a, b, d);
        tris.emplace_back(a, d, c);
      }
    auto [gid, labels] = add_mesh(m.device, m.scene, verts, tris,
                                  std::vector<std::uint16_t>(tris.size(), id(SemanticClass::Ground)));
    put(m.labels, gid, std::move(labels));
  }
  if (!world.cones.empty()) {
    auto [gid, labels] = add_cones(m.device, m.scene, world.cones);
    put(m.labels, gid, std::move(labels));
  }
  if (!world.discs.empty()) {
    auto [gid, labels] = add_points(m.device, m.scene, world.discs, true);
    put(m.labels, gid, std::move(labels));
  }
  if (!world.spheres.empty()) {
    auto [gid, labels] = add_points(m.device, m.scene, world.spheres, false);
    put(m.labels, gid, std::move(labels));
  }
  for (const Mesh& mesh : world.meshes) {
    auto [gid, labels] = add_mesh(m.device, m.scene, mesh.vertices, mesh.triangles,
                                  std::vector<std::uint16_t>(mesh.triangles.size(), mesh.label));
    put(m.labels, gid, std::move(labels));
  }
  rtcCommitScene(m.scene);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) embree_fail(m.device, "building the scene");
  // People: their own scene of cones, instanced with a transform per time into a small
  // scene of their own, so moving them never rebuilds the static BVH.
  if (!world.people.empty()) m.dynamic = rtcNewScene(m.device);
  for (const WalkingPerson& person : world.people) {
    Impl::Person p;
    p.local = rtcNewScene(m.device);
    auto [gid, labels] = add_cones(m.device, p.local, person.body);
    (void)gid;
    p.labels = std::move(labels);
    rtcCommitScene(p.local);
    p.instance = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(p.instance, p.local);
    const Eigen::Matrix4f I = Eigen::Matrix4f::Identity();
    rtcSetGeometryTransform(p.instance, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, I.data());
    rtcCommitGeometry(p.instance);
    p.instance_id = rtcAttachGeometry(m.dynamic, p.instance);
    rtcReleaseGeometry(p.instance);
    m.people.push_back(std::move(p));
  }
  set_time(0.0);
}

Scene::~Scene() = default;

void Scene::set_time(double t) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.people.size(); ++i) {
    const SE3 pose = world_.people[i].pose_at(t, world_.terrain);
    const Eigen::Matrix4f T = pose.matrix().cast<float>();
    m.people[i].rotation = pose.rotation();
    rtcSetGeometryTransform(m.people[i].instance, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, T.data());
    rtcCommitGeometry(m.people[i].instance);
  }
  if (m.dynamic) rtcCommitScene(m.dynamic);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) embree_fail(m.device, "moving dynamic objects");
}

Hit Scene::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range) const {
  const Impl& m = *impl_;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = float(origin.x()), rh.ray.org_y = float(origin.y()), rh.ray.org_z = float(origin.z());
  rh.ray.dir_x = float(direction.x()), rh.ray.dir_y = float(direction.y()), rh.ray.dir_z = float(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = float(max_range);
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m.scene, &ctx, &rh);
  if (m.dynamic) {
    // A person in front of the static hit wins (tfar is already the static hit's range).
    RTCRayHit dh = rh;
    dh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    dh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(m.dynamic, &ctx, &dh);
    if (dh.hit.geomID != RTC_INVALID_GEOMETRY_ID) rh = dh;
  }
  Hit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  h.hit = true;
  h.range = rh.ray.tfar;
  Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
    // Instanced geometry reports its normal in the instance's local frame.
    h.label = id(SemanticClass::Dynamic);
    for (const auto& p : m.people)
      if (p.instance_id == rh.hit.instID[0]) {
        h.label = p.labels.at(rh.hit.primID);
        n = p.rotation * n;
        break;
      }
  } else {
    h.label = m.labels.at(rh.hit.geomID).at(rh.hit.primID);
  }
  const double len = n.norm();
  n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(-direction);
  if (n.dot(direction) > 0) n = -n;
  h.normal = n;
  return h;
}

}  // namespace sylva::sim
