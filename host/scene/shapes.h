// shapes.h: the geometry of scene objects: quads, boxes, icospheres and
// meshes (inline or from a file) as TriMesh, and the object transform.
#ifndef QUASAR_SCENE_SHAPES_H
#define QUASAR_SCENE_SHAPES_H

#include "scene/json_node.h"
#include "scene/mesh_io.h"

namespace quasar {

// p' = R (S p) + t with R the product of the rotations in order (the first
// listed is applied first); normals n' = R (S^-1 n).
struct Transform {
  float m[3][3];   // R S
  float nm[3][3];  // R S^-1 (normals; normalised after)
  vec3 t;
  bool flips;      // det(S) < 0: winding reversed to keep the front side
};

// The object's "transform" block (identity when absent).
Transform parse_transform(const JNode& object);

// The object's shape in object space. Also checks the object's keys: the
// common ones (shape, material, transform, emission, sensor, name) plus those
// of its shape. `max_triangles` bounds what may be generated or loaded.
TriMesh build_shape(const JNode& object, size_t max_triangles);

void apply_transform(TriMesh& mesh, const Transform& xf);

// Area and unit geometric normal of the triangle (p0, p1, p2), in double: in
// float the edge cross product overflows past edges of ~1e19 m and a float
// normalisation loses large triangles (issue 14, item 4). The area is 0 for a
// degenerate triangle or non-finite corners, and may exceed FLT_MAX.
struct TriangleGeometry {
  double area = 0.0;
  vec3 normal = {0, 0, 0};
};
TriangleGeometry triangle_geometry(vec3 p0, vec3 p1, vec3 p2);

// An analytic shape (FEAT_ANALYTIC, intersect.h): a sphere with "exact": true,
// or a disk; world space (the object's transform applied, which must be a
// similarity: rotation, uniform scale, translation).
struct AnalyticShape {
  int kind = 0;  // PRIM_SPHERE, PRIM_DISK
  vec3 center = {0, 0, 0};
  vec3 normal = {0, 0, 1};  // disk: unit, its front
  float radius = 0.0f;
  // Sphere: the object's x and y axes in the world (unit) and +1, or -1
  // where the transform mirrors (the z axis is handed x cross y): its
  // texture coordinates follow the object's axes, as the icosphere's do.
  vec3 axis_x = {1, 0, 0}, axis_y = {0, 1, 0};
  float handed = 1.0f;
};
// True (and *out filled, keys checked) when the object is an exact sphere or
// a disk; false for every other shape (build_shape makes its triangles).
bool build_analytic_shape(const JNode& object, const Transform& xf, AnalyticShape* out);

// Finest icosphere subdivision level accepted (20 * 4^6 = 81920 triangles).
constexpr int kMaxSphereSubdivisions = 6;

}  // namespace quasar

#endif
