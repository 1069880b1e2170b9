#pragma once
// OpenEXR export and import of SH maps: one scanline, multi-channel EXR file with one channel per
// coefficient and colour, named "l<l>m<m>.<colour>" (layer per coefficient, e.g. "l2m-1.G"; colour
// Y for one channel, R G B (A) for three (four), c<i> otherwise), lossless ZIP or PIZ compression,
// and the dataset metadata as header attributes: pif.lmax and pif.channels (int), pif.basis
// (string), and every caller attribute as a string "pif.<key>". FLOAT channels round-trip bit for
// bit; HALF channels halve the size with a 10-bit mantissa (relative error <= 2^-11).

#include <map>
#include <string>

#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Lossless EXR compressions offered for SH maps.
enum class ExrCompression { kZip, kPiz };

// Options of the EXR writer.
struct ExrMapsOptions {
  bool half = false;  // HALF channels instead of FLOAT
  ExrCompression compression = ExrCompression::kZip;
};

// Writes maps to `path` atomically. attributes: extra string attributes, stored as "pif.<key>"
// (keys of letters, digits, '_' and '.'). Fails with kInvalidInput for empty maps or a bad key,
// kIoError if the file cannot be written.
Status WriteShMapsExr(const std::string& path, const ShMaps& maps,
                      const std::map<std::string, std::string>& attributes = {},
                      const ExrMapsOptions& options = {});

// Reads maps written by WriteShMapsExr (FLOAT or HALF channels). attributes (may be null) receives
// the "pif.<key>" string attributes without the prefix. Fails with one line naming the file and
// what is missing or wrong.
Status ReadShMapsExr(const std::string& path, ShMaps* maps,
                     std::map<std::string, std::string>* attributes = nullptr);

// Name of the EXR channel of coefficient k (ShIndex order) and colour c of `channels` colours.
std::string ExrChannelName(int k, int c, int channels);

}  // namespace pif
