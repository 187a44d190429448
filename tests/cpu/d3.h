// d3.h: double-precision 3-vectors for the reference side of tests (test_analytic.cpp,
// test_light_sampling.cpp): a float vec3 widened by dd(), the usual operators.
#pragma once
#include <cmath>

#include "kernels/shared/qcompat.h"

namespace d3 {

struct D3 {
  double x, y, z;
};
inline D3 dd(vec3 v) { return {v.x, v.y, v.z}; }
inline D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline D3 operator*(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double len(D3 a) { return std::sqrt(dot(a, a)); }
inline D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

}  // namespace d3
