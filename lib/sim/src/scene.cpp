#include "rigcal/sim/scene.h"

#include <cmath>
#include <limits>

namespace rigcal::sim {

int Scene::addFace(const Vec3& center, const Vec3& axis_u, const Vec3& axis_v, double half_u,
                   double half_v, double reflectivity) {
  Face f;
  f.id = static_cast<int>(faces.size());
  f.center = center;
  f.axis_u = axis_u.normalized();
  // Orthogonalise v against u so the rectangle test below is exact.
  f.axis_v = (axis_v - axis_v.dot(f.axis_u) * f.axis_u).normalized();
  f.half_u = half_u;
  f.half_v = half_v;
  f.reflectivity = reflectivity;
  faces.push_back(f);
  return f.id;
}

void Scene::addBox(const Vec3& base_center, const Vec3& size, double yaw_rad, bool with_bottom,
                   bool with_top, double reflectivity) {
  const Mat3 R = expSO3(Vec3(0.0, 0.0, yaw_rad));
  const Vec3 ex = R.col(0), ey = R.col(1), ez = Vec3::UnitZ();
  const Vec3 c = base_center + 0.5 * size.z() * ez;
  const double hx = 0.5 * size.x(), hy = 0.5 * size.y(), hz = 0.5 * size.z();
  // Slightly different reflectivity per face so intensity is not constant over a box.
  addFace(c + hx * ex, ey, ez, hy, hz, reflectivity);
  addFace(c - hx * ex, ez, ey, hz, hy, reflectivity * 0.9);
  addFace(c + hy * ey, ez, ex, hz, hx, reflectivity * 0.8);
  addFace(c - hy * ey, ex, ez, hx, hz, reflectivity * 0.95);
  if (with_top) addFace(c + hz * ez, ex, ey, hx, hy, reflectivity * 0.85);
  if (with_bottom) addFace(c - hz * ez, ey, ex, hy, hx, reflectivity * 0.85);
}

std::optional<RayHit> Scene::cast(const Vec3& origin, const Vec3& dir, double min_range_m,
                                  double max_range_m) const {
  RayHit best;
  best.range_m = max_range_m;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = faces[i];
    const Vec3 n = f.axis_u.cross(f.axis_v);
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-12) continue;
    const double s = n.dot(f.center - origin) / denom;
    if (s <= min_range_m || s >= best.range_m) continue;
    const Vec3 q = origin + s * dir - f.center;
    if (std::abs(q.dot(f.axis_u)) > f.half_u || std::abs(q.dot(f.axis_v)) > f.half_v) continue;
    best.range_m = s;
    best.face_index = static_cast<int>(i);
  }
  if (best.face_index < 0) return std::nullopt;
  return best;
}

std::vector<ScenePlane> Scene::planes() const {
  std::vector<ScenePlane> out;
  out.reserve(faces.size());
  for (const Face& f : faces) {
    ScenePlane p;
    p.id = f.id;
    p.normal = f.normal();
    p.offset = p.normal.dot(f.center);
    out.push_back(p);
  }
  return out;
}

std::string sceneKindName(SceneKind kind) {
  switch (kind) {
    case SceneKind::kRoom: return "room";
    case SceneKind::kOutdoor: return "outdoor";
    case SceneKind::kCorridor: return "corridor";
    case SceneKind::kField: return "field";
  }
  return "unknown";
}

bool parseSceneKind(const std::string& name, SceneKind* kind) {
  for (SceneKind k : {SceneKind::kRoom, SceneKind::kOutdoor, SceneKind::kCorridor, SceneKind::kField}) {
    if (sceneKindName(k) == name) {
      *kind = k;
      return true;
    }
  }
  return false;
}

namespace {

constexpr double kDeg = M_PI / 180.0;
const Vec3 kX = Vec3::UnitX(), kY = Vec3::UnitY(), kZ = Vec3::UnitZ();

void addGround(Scene& scene, double half_extent) {
  scene.addFace(Vec3::Zero(), kX, kY, half_extent, half_extent, 0.3);
}

// An indoor hall: floor, ceiling, four walls, pillars, furniture boxes and one leaning panel.
void buildRoom(Scene& scene, const SceneSettings& s) {
  const double hx = 0.5 * s.length_m, hy = 0.5 * s.width_m, h = s.height_m;
  scene.addFace(Vec3::Zero(), kX, kY, hx, hy, 0.35);                     // floor (normal +z)
  scene.addFace(Vec3(0, 0, h), kY, kX, hy, hx, 0.6);                     // ceiling (normal -z)
  scene.addFace(Vec3(hx, 0, 0.5 * h), kZ, kY, 0.5 * h, hy, 0.7);         // wall +x (normal -x)
  scene.addFace(Vec3(-hx, 0, 0.5 * h), kY, kZ, hy, 0.5 * h, 0.65);       // wall -x (normal +x)
  scene.addFace(Vec3(0, hy, 0.5 * h), kX, kZ, hx, 0.5 * h, 0.75);        // wall +y (normal -y)
  scene.addFace(Vec3(0, -hy, 0.5 * h), kZ, kX, 0.5 * h, hx, 0.55);       // wall -y (normal +y)
  if (!s.clutter) return;
  const double sx = s.length_m / 20.0, sy = s.width_m / 15.0;
  for (const auto& p : {Vec3(5.0, 3.75, 0), Vec3(-5.0, 3.75, 0), Vec3(5.0, -3.75, 0),
                        Vec3(-5.0, -3.75, 0)}) {
    scene.addBox(Vec3(p.x() * sx, p.y() * sy, 0.0), Vec3(0.6, 0.6, h), 0.0, false, false, 0.8);
  }
  struct Furniture {
    double x, y, sx, sy, sz, yaw_deg;
  };
  const Furniture furniture[] = {{-6.5, 4.8, 2.0, 1.0, 1.2, 20.0},  {6.2, -5.0, 1.5, 1.5, 0.9, -35.0},
                                 {-2.5, -6.0, 3.0, 0.8, 2.0, 0.0},  {7.8, 3.8, 1.2, 2.4, 1.6, 50.0},
                                 {-8.2, -2.0, 1.0, 1.0, 0.75, 10.0}, {3.5, 6.0, 2.5, 1.0, 1.0, -15.0}};
  for (const Furniture& f : furniture) {
    scene.addBox(Vec3(f.x * sx, f.y * sy, 0.0), Vec3(f.sx, f.sy, f.sz), f.yaw_deg * kDeg, false,
                 true, 0.5);
  }
  // A 2.4 m panel leaning against the -x wall at 60 degrees (foot 1.3 m from the wall, top 0.1 m
  // from it): a normal that is neither level nor vertical.
  const Vec3 up_slope(-std::cos(60.0 * kDeg), 0.0, std::sin(60.0 * kDeg));
  scene.addFace(Vec3(-hx + 1.3, 1.5 * sy, 0.0) + 1.2 * up_slope, kY, up_slope, 1.0, 1.2, 0.9);
}

// Ground, building facades at several angles, poles and parked cars.
void buildOutdoor(Scene& scene, const SceneSettings& s) {
  const double k = s.length_m / 20.0;
  addGround(scene, 4.0 * s.length_m);
  struct Building {
    double x, y, sx, sy, sz, yaw_deg;
  };
  const Building buildings[] = {{25, 5, 10, 30, 12, 15},  {-22, -8, 12, 20, 9, -25},
                                {5, -28, 30, 8, 15, 5},   {-8, 26, 18, 10, 7, 40},
                                {28, -22, 10, 10, 20, -50}};
  for (const Building& b : buildings) {
    scene.addBox(Vec3(b.x * k, b.y * k, 0.0), Vec3(b.sx * k, b.sy * k, b.sz), b.yaw_deg * kDeg,
                 false, true, 0.6);
  }
  if (!s.clutter) return;
  for (const auto& p : {Vec3(6, 6, 0), Vec3(-7, 4, 0), Vec3(4, -9, 0), Vec3(-5, -7, 0),
                        Vec3(10, -2, 0)}) {
    scene.addBox(Vec3(p.x() * k, p.y() * k, 0.0), Vec3(0.2, 0.2, 5.0), 0.3, false, true, 0.9);
  }
  struct Car {
    double x, y, yaw_deg;
  };
  for (const Car& c : {Car{8, -5, 10}, Car{-9, -1, 95}, Car{3, 10, -30}, Car{-3, -12, 170}}) {
    scene.addBox(Vec3(c.x * k, c.y * k, 0.0), Vec3(4.5, 1.8, 1.5), c.yaw_deg * kDeg, false, true,
                 0.7);
  }
}

// Two long walls and a floor, open at both ends and on top: translation along x is degenerate.
void buildCorridor(Scene& scene, const SceneSettings& s) {
  const double hx = 0.5 * s.length_m, hy = 0.5 * s.width_m, h = s.height_m;
  scene.addFace(Vec3::Zero(), kX, kY, hx, hy, 0.35);
  scene.addFace(Vec3(0, hy, 0.5 * h), kX, kZ, hx, 0.5 * h, 0.7);
  scene.addFace(Vec3(0, -hy, 0.5 * h), kZ, kX, 0.5 * h, hx, 0.6);
}

}  // namespace

Scene makeScene(const SceneSettings& settings) {
  Scene scene;
  scene.name = sceneKindName(settings.kind);
  switch (settings.kind) {
    case SceneKind::kRoom: buildRoom(scene, settings); break;
    case SceneKind::kOutdoor: buildOutdoor(scene, settings); break;
    case SceneKind::kCorridor: buildCorridor(scene, settings); break;
    case SceneKind::kField: addGround(scene, 4.0 * settings.length_m); break;
  }
  return scene;
}

}  // namespace rigcal::sim
