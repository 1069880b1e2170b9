#pragma once
// The `.lp` light file of Highlight-RTI tools (RTIBuilder, Relight, RTITool, PTMfitter): a count
// line, then one `filename x y z` line per photograph. A tolerant reader: extra tokens after the
// count, filenames with spaces, relative Windows paths, bare index numbers, CRLF line ends, a UTF-8
// byte order mark, blank lines and `#` comments are accepted; a bad count, a short or non-numeric
// line, a zero-length or non-finite vector and a count mismatch are rejected with the line number.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pif/util/status.h"

namespace pif {

// Largest count line accepted (Relight's limit); a guard against a garbage first line.
constexpr int kLpMaxLights = 100000;
// A light vector shorter than this is rejected as zero-length (Relight's threshold).
constexpr double kLpMinNorm = 1e-4;

// One light of an `.lp` file.
struct LpLight {
  std::string name;        // filename as written, backslashes turned into '/', or a bare index
  Eigen::Vector3d dir_lp;  // unit light direction in the .lp (RTI) frame: x right, y up, z to cam
  int line = 0;            // 1-based line number in the file, for messages
};

// Parses the text of an `.lp` file. `source` names it in messages ("dirs.lp:7: ..."). Fails with
// kInvalidInput and one line naming the line number and the rule broken.
Status ParseLp(std::string_view text, const std::string& source, std::vector<LpLight>* lights);

// Reads and parses an `.lp` file (kNotFound if it is missing).
Status ReadLp(const std::string& path, std::vector<LpLight>* lights);

// Formats lights as `.lp` text (count line, then `name x y z`, 6 decimals, LF line ends).
std::string FormatLp(const std::vector<LpLight>& lights);

// The one conversion of an `.lp` direction to the pif light frame. Both frames have x right and y
// up in the image and z towards the camera; for the usual capture (camera above a table, looking
// down) that is the table frame, z up off the table, so θ (from +z) is the light's zenith angle and
// the lit hemisphere is z > 0. The mapping is therefore the identity on axes; it normalises. (The
// OpenCV camera frame of such a camera is (x, -y, -z) of this one.) Throws std::invalid_argument on
// a vector shorter than kLpMinNorm or a non-finite one.
Eigen::Vector3d LightDirFromLp(const Eigen::Vector3d& dir_lp);

// The inverse of LightDirFromLp (for writing `.lp` files and for `pif relight --light`).
Eigen::Vector3d LpFromLightDir(const Eigen::Vector3d& light_dir);

// Finds the image file an `.lp` entry names inside `dir`: the path as written (relative to `dir`),
// then its last path component, compared case-insensitively; a bare index matches a file whose
// stem is that number (leading zeros ignored). Returns the full path, or kNotFound naming the
// `.lp` line.
Status ResolveLpImage(const std::string& dir, const LpLight& light, const std::string& lp_source,
                      std::string* path);

}  // namespace pif
