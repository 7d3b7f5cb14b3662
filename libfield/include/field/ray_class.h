// The classes of rays a renderer casts, for per-object effect flags (vlib's vlToggle):
// primary (camera) rays, secondary rays (reflected and refracted rays, and everything
// they see), and shadow rays towards the lights.
#pragma once

namespace field {

enum class RayClass { Primary = 0, Secondary = 1, Shadow = 2 };
constexpr int kNumRayClasses = 3;
const char* rayClassName(RayClass c);  // "primary", "secondary", "shadow"

}  // namespace field
