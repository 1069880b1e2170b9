#include "geometry/sphere_kind.h"

namespace pif {

const char* SphereKindName(SphereKind kind) {
  switch (kind) {
    case SphereKind::kMirror:
      return "mirror";
    case SphereKind::kGlossyBlack:
      return "glossy_black";
    case SphereKind::kMatteWhite:
      return "matte_white";
    case SphereKind::kDiffuse:
      return "diffuse";
    case SphereKind::kUnknown:
      return "unknown";
  }
  return "unknown";
}

bool ParseSphereKind(const std::string& name, SphereKind* kind) {
  for (SphereKind k : {SphereKind::kMirror, SphereKind::kGlossyBlack, SphereKind::kMatteWhite,
                       SphereKind::kDiffuse, SphereKind::kUnknown}) {
    if (name == SphereKindName(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

SphereKind RigKindOf(SphereKind kind) {
  return kind == SphereKind::kDiffuse ? SphereKind::kUnknown : kind;
}

}  // namespace pif
