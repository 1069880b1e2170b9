#pragma once
// A surface from the dataset itself: each pixel's normal from its SH coefficients, and a height
// field integrated from the normals' gradients (for lights at a finite distance when a dataset has
// neither a depth map nor a calibrated object: capture/dataset_geometry.h).
//
// The normal: a Lambertian surface's response max(0, n.l) has band-1 SH coefficients proportional
// to n (c_1,-1 : c_1,0 : c_1,1 = -n_y : n_z : -n_x with the Condon-Shortley phase), and a glossy
// one keeps its diffuse part's; the mean over the channels is used. The integration: least squares
// over the pixel grid, Σ w (h[x+1] - h[x] - gx)^2 + w (h[y+1] - h[y] - gy)^2 + ε h^2 (ε fixes the
// free constant), by conjugate gradients on its normal equations.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pif/image.h"

namespace pif {

// Unit normals (light frame) of every pixel of maps in the plain SH basis (ToShBasis); pixels
// outside `mask` (1 = fitted; empty: all) or without band 1 get (0, 0, 0). Throws
// std::invalid_argument for another basis or lmax < 1.
std::vector<Eigen::Vector3f> NormalsFromShMaps(const ShMaps& maps_sh,
                                               const std::vector<uint8_t>& mask);

// Heights (row-major, width*height) whose forward differences best match `gx` (h[x+1] - h[x]) and
// `gy` (h[y+1] - h[y]) with per-pixel weights `weight` (>= 0; a difference uses the smaller of its
// two pixels' weights). The result has mean 0 over pixels of positive weight. Throws
// std::invalid_argument on sizes that disagree.
std::vector<double> IntegrateGradients(int width, int height, const std::vector<double>& gx,
                                       const std::vector<double>& gy,
                                       const std::vector<double>& weight);

}  // namespace pif
