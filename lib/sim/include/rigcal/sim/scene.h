// Scenes of the simulator: finite planar rectangles ("faces"), ray-cast analytically. A box is six
// faces (five when it stands on the floor), each with its own id, so every planar face of the scene
// has a unique id that the simulated points carry as their plane_id label.
//
// Frame: the scene frame S, z up, floor (ground) at z = 0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"

namespace rigcal::sim {

/// A planar rectangle: points c + a u + b v with |a| <= half_u, |b| <= half_v.
struct Face {
  int id = 0;                 ///< unique per face, the plane_id of the points that hit it
  Vec3 center = Vec3::Zero(); ///< [m]
  Vec3 axis_u = Vec3::UnitX();///< unit, in the plane
  Vec3 axis_v = Vec3::UnitY();///< unit, in the plane, orthogonal to axis_u
  double half_u = 1.0;        ///< half extent along axis_u [m]
  double half_v = 1.0;        ///< half extent along axis_v [m]
  double reflectivity = 0.5;  ///< in [0, 1], scales the simulated intensity

  Vec3 normal() const { return axis_u.cross(axis_v).normalized(); }
};

/// The infinite plane n . p = offset of a face (n unit), the form tests check points against.
struct ScenePlane {
  int id = 0;
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;  ///< [m]
};

enum class SceneKind { kRoom, kOutdoor, kCorridor, kField };

/// Scene choice and size. Each kind reads the sizes it needs; defaults give the scenes.
struct SceneSettings {
  SceneKind kind = SceneKind::kRoom;
  double length_m = 20.0;  ///< room / corridor length along x [m]; outdoor and field: extent [m]
  double width_m = 15.0;   ///< room width along y; corridor width [m]
  double height_m = 4.0;   ///< room ceiling height; corridor wall height [m]
  bool clutter = true;     ///< room: pillars and furniture boxes; outdoor: poles and parked cars
  /// True when every size is > 0 (and finite); else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct RayHit {
  double range_m = 0.0;   ///< distance along the unit ray [m]
  int face_index = -1;    ///< index into Scene::faces
};

class Scene {
 public:
  std::string name;
  std::vector<Face> faces;

  /// Nearest face hit by the ray origin + s dir (dir unit) with s in (min_range, max_range).
  std::optional<RayHit> cast(const Vec3& origin, const Vec3& dir, double min_range_m,
                             double max_range_m) const;

  /// Adds a rectangle and returns its id (= its index).
  int addFace(const Vec3& center, const Vec3& axis_u, const Vec3& axis_v, double half_u,
              double half_v, double reflectivity);
  /// Adds the faces of a box of size (sx, sy, sz) [m] whose base centre is at base_center, rotated
  /// by yaw [rad] about z. with_bottom = false leaves out the face on the floor, with_top = false
  /// the face under the ceiling.
  void addBox(const Vec3& base_center, const Vec3& size, double yaw_rad, bool with_bottom,
              bool with_top, double reflectivity);

  std::vector<ScenePlane> planes() const;
};

std::string sceneKindName(SceneKind kind);
/// Parses room | outdoor | corridor | field; false when the name is unknown.
bool parseSceneKind(const std::string& name, SceneKind* kind);

/// Builds the scene for the settings (deterministic: no randomness in the geometry).
Scene makeScene(const SceneSettings& settings);

}  // namespace rigcal::sim
