#pragma once
// The room's bright reflections in the spheres, from a frame with the spotlight off: a lamp or a
// window seen in a chrome sphere clips as hard as the spotlight's highlight, and where the two
// touch they merge into one blob whose outline is no longer the highlight's. The tracker leaves
// these pixels out of its highlight search (GreyRoi::room).

#include <cstdint>
#include <vector>

namespace pif {

// Flags (row-major width x height, 1 = room) of the pixels of `grey` (normalised: 1 = clip
// level) at or above `level`, grown by `grow_px` pixels (8-connected). Throws
// std::invalid_argument for a negative size or growth.
std::vector<uint8_t> RoomReflectionMask(const float* grey, int width, int height, double level,
                                        int grow_px);

}  // namespace pif
