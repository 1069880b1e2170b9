#pragma once
// An existing Highlight-RTI capture (a folder of photographs plus an `.lp` light file) loaded into
// the per-light sample buffer the SH fitter reads: one image is decoded at a time and converted
// into the buffer in the fitting colour space, so only the buffer stays in memory.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/io/image_file.h"
#include "pif/util/status.h"

namespace pif {

// Options of LoadRtiCapture.
struct RtiLoadOptions {
  std::string images_dir;  // folder holding the photographs
  std::string lp_path;     // the `.lp` light file
  // Colour space the samples are stored (and fitted) in: sRGB code values or linear light.
  ColorEncoding fit_space = ColorEncoding::kSrgb;
  // Leave out one light (index into the .lp order, -1 = none): for leave-one-out evaluation.
  int skip_light = -1;
  bool quiet = false;  // no progress line

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// The loaded capture.
struct RtiCapture {
  std::vector<Eigen::Vector3d> light_dirs;  // unit directions in the pif light frame, per image
  std::vector<std::string> files;           // resolved image paths, per image
  std::vector<PlanarImage> images;          // samples per light, in fit_space, values in [0, 1]
  ColorEncoding source_encoding = ColorEncoding::kSrgb;  // how the files are encoded
  ColorEncoding fit_space = ColorEncoding::kSrgb;        // how `images` are encoded
  int bit_depth = 8;                                     // of the files (8, 16, or EXR 16/32)
  int width = 0;
  int height = 0;
  int channels = 0;
};

// Reads the `.lp` file, resolves each line's image, decodes the images one at a time into the
// sample buffer and checks that all have the first one's size and channel count. Fails with one
// line naming the `.lp` line for a missing or unreadable image or a size mismatch (exit code 2).
Status LoadRtiCapture(const RtiLoadOptions& options, RtiCapture* capture);

// Code-value levels of a clipped sample, in `space` units, for integer files of `bit_depth`:
// saturated at or above the second-highest code, black at or below code 0.
double SaturationLevel(ColorEncoding space, int bit_depth);
double BlackLevel(ColorEncoding space, int bit_depth);

}  // namespace pif
