#pragma once
// What a sphere in a rig or a synthetic scene is made of: the one list the synthetic camera renders
// from, calibration writes to rig.json and the tracker reads highlights by.

#include <string>

namespace pif {

// The material of a sphere, as far as tracking cares.
enum class SphereKind {
  kMirror,       // chrome: a sharp reflection of the light
  kGlossyBlack,  // black glossy: a small specular highlight on a dark ball
  kMatteWhite,   // white Lambertian: the light's intensity reference
  kDiffuse,      // a plain grey object of a synthetic scene, not a calibration sphere
  kUnknown,      // a calibration sphere whose kind was not told or found
};

// "mirror", "glossy_black", "matte_white", "diffuse", "unknown".
const char* SphereKindName(SphereKind kind);
// Parses a kind name; false if unknown.
bool ParseSphereKind(const std::string& name, SphereKind* kind);
// The kind a rig records for a sphere of this kind: a plain diffuse object is an unknown sphere.
SphereKind RigKindOf(SphereKind kind);

}  // namespace pif
