#pragma once
// Analytic test images for the calibration tests (not a scene renderer): the exact silhouette of a
// sphere through a distorted pinhole camera, anti-aliased by supersampling, plus Gaussian noise.

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "geometry/camera.h"
#include "pif/util/random.h"

namespace pif::testing {

// Paints the silhouette of a sphere (centre_in_cam, radius metres) with value `inside` over `img`
// (CV_32FC1), each pixel's coverage computed on a `ss` x `ss` grid of sub-pixel rays.
void PaintSphere(const Camera& camera, const Eigen::Vector3d& center_in_cam, double radius,
                 float inside, int ss, cv::Mat* img);

// Adds zero-mean Gaussian noise of `sigma` (image units) to every pixel.
void AddNoise(double sigma, Rng* rng, cv::Mat* img);

// A typical test camera: 1280 x 960, f = 1600 px, mild barrel distortion.
Camera TestCamera();

}  // namespace pif::testing
