#pragma once
// The centre of a large clipped highlight core. A real flash or lamp seen in a glossy sphere
// saturates hundreds to thousands of pixels, and lens streaks, stars and bloom reach out of the
// core: its mean, median or rim contour follow them. The deep inside of the core does not: thin
// streaks have no depth. The centre is the depth-weighted mean of the pixels whose distance to the
// core's outside is at least half the core's inscribed radius.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pif {

// Squared Euclidean distance (pixels^2) from each pixel of a width x height mask (row-major,
// non-zero = inside) to the nearest outside pixel; pixels beyond the mask's border count as
// outside. Exact, linear time (Felzenszwalb and Huttenlocher, "Distance transforms of sampled
// functions", Theory of Computing 2012).
std::vector<float> SquaredDistanceToOutside(const std::vector<uint8_t>& inside, int width,
                                            int height);

// The depth-weighted centre (mask pixels) of the deep inside of `inside` (see above), the
// inscribed radius (pixels, 1 for a lone pixel) and the deep inside's elongation (ratio of its
// principal second moments' square roots, >= 1: a core smeared by motion). False for an empty
// mask.
bool DeepCoreCenter(const std::vector<uint8_t>& inside, int width, int height,
                    Eigen::Vector2d* center, double* depth_px, double* elongation);

}  // namespace pif
