#pragma once
// What `pif view` serves about a dataset, built once when the server starts: a JSON description
// (header, metadata, the coverage record) and the decoded maps in the real orthonormal SH basis as
// one binary the page uploads into a WebGL2 texture array. Format: docs/viewer.md.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pif/image.h"
#include "pif/io/pif_file.h"
#include "pif/util/status.h"

namespace pif {

// Bytes of the maps.bin header: the magic, then six little-endian uint32 fields.
constexpr size_t kViewMapsHeaderBytes = 32;
// Magic of maps.bin (8 bytes, no terminator).
constexpr char kViewMapsMagic[] = "PIFVIEW1";
// maps.bin element type code for IEEE 754 binary16 (half float).
constexpr uint32_t kViewMapsFloat16 = 1;

// The served content of one dataset.
struct ViewContent {
  std::string dataset_json;  // GET /dataset.json
  std::string maps_bin;      // GET /maps.bin
};

// Number of RGBA layers maps.bin holds: channels * ceil(ShCount(lmax) / 4).
int ViewMapsLayers(int channels, int lmax);

// maps.bin of `maps`: the header (magic, width, height, channels, lmax, groups G = ceil(K / 4),
// element type), then channels * G layers of width x height RGBA texels, rows top to bottom. Layer
// c * G + g, component q, holds c_sh of coefficient k = 4 g + q of channel c (0 for k >= K), where
// c_sh = T u with T = ShFromBasis(maps.basis, lmax): the maps in the real orthonormal SH basis
// whatever basis they are stored in. Elements are half floats (round to nearest).
std::string EncodeViewMaps(const ShMaps& maps);

// Reads maps.bin back into real-SH maps (basis kSh; values rounded to half floats). For tests and
// tools; kInvalidInput if the bytes are not a maps.bin.
Status DecodeViewMaps(const std::string& bytes, ShMaps* maps);

// The light directions of the dataset's coverage record: the metadata JSON's top-level
// "light_dirs", a list of [x, y, z] (light frame), each normalised. Empty when the metadata is
// absent, not JSON, or has no such list; entries that are not three finite numbers of non-zero
// length are skipped.
std::vector<Eigen::Vector3d> CoverageLightDirs(const std::string& metadata_json);

// dataset.json: {"name", "width", "height", "channels", "lmax", "coeff_count", "stored_basis",
// "served_basis", "light_frame", "colour_space", "srgb_maps", "units", "metadata" (the metadata
// object or null), "light_dirs" (list or null: no coverage record), "maps" {"url", "dtype",
// "groups", "layers", "bytes"}}.
std::string ViewDatasetJson(const PifDataset& dataset, const std::string& name);

// Reads the dataset file, decodes its maps on `threads` threads and builds the content. The
// status of ReadPifFile on a missing or bad file.
Status LoadViewContent(const std::string& path, int threads, ViewContent* content);

}  // namespace pif
