#pragma once
// How well a capture's light directions cover the hemisphere: for the live capture's feedback
// (where to move the light next) and for `pif coverage`. The hemisphere is a Fibonacci grid of
// equal-area points; each keeps the angle to its nearest sample, updated per sample in O(grid).
// Directions are unit vectors with z up (the hemisphere's pole): the table frame, or the RTI (.lp)
// frame.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "pif/util/status.h"

namespace pif {

// Options of HemisphereCoverage.
struct CoverageOptions {
  int grid_points = 4000;  // Fibonacci grid of the upper hemisphere (z >= 0); spacing ~2.3 deg
  double covered_within_deg = 10;  // a grid point is covered when a sample lies within this angle
  // The grid starts this far above the horizon: grazing lights a hand cannot reach (and RTI domes
  // do not hold) are no gap. 0: the whole hemisphere.
  double min_elevation_deg = 0;

  // False, with the violated rule in `why`, unless 10 <= grid_points <= 1e6 and
  // 0 < covered_within_deg <= 90.
  bool Check(std::string* why) const;
};

// An empty cap of the hemisphere: no sample lies closer than radius_deg to its centre.
struct CoverageGap {
  Eigen::Vector3d dir;  // centre, unit, z up
  double radius_deg = 0;
};

// The coverage of the hemisphere by a growing set of sample directions.
class HemisphereCoverage {
 public:
  // Throws std::invalid_argument when `options` fail Check().
  explicit HemisphereCoverage(const CoverageOptions& options = {});

  // Adds one sample direction (normalised here; z up; one below the horizon counts only by its
  // distance to hemisphere points). O(grid). Throws std::invalid_argument on a zero-length or
  // non-finite vector.
  void Add(const Eigen::Vector3d& dir);

  // The options it was built with.
  const CoverageOptions& options() const { return options_; }
  // The samples added, normalised, in order.
  const std::vector<Eigen::Vector3d>& samples() const { return samples_; }
  // The grid's points (unit, z >= 0), each standing for 2π / size() steradians.
  const std::vector<Eigen::Vector3d>& grid() const { return grid_; }
  // Angle (degrees) from grid point i to its nearest sample; 180 before any sample.
  double nearest_deg(int i) const;

  // The largest angle from any hemisphere grid point to its nearest sample: the radius of the
  // largest empty cap centred on the hemisphere, in [0, 180]. A first sample on the horizon leaves
  // ~180 at the opposite horizon, so with no sample it is 180 (not the 90 of a cap about the pole
  // that holds the hemisphere): adding a sample never increases it. Under-estimates the continuous
  // value by less than grid_spacing_deg().
  double max_gap_deg() const;
  // The centre of that cap: where the light should go next (the pole with no sample).
  Eigen::Vector3d largest_gap_dir() const;
  // Where to send the light next from `from` (unit): the nearest grid point whose gap is at least
  // `fraction` of the largest, so a person is sent to the closest of several near-equal gaps rather
  // than across the dome and back. largest_gap_dir() with no sample.
  Eigen::Vector3d NearestLargeGapDir(const Eigen::Vector3d& from, double fraction = 0.8) const;
  // Solid angle (steradians) of the covered grid points; the whole zone is zone_sr().
  double covered_sr() const;
  // Solid angle of the zone the grid covers: 2π (1 - sin(min_elevation)), 2π for the hemisphere.
  double zone_sr() const;
  // The side (degrees) of one grid point's square of area: sqrt(zone_sr / grid_points) radians.
  double grid_spacing_deg() const;

  // The k largest separate gaps with radius >= min_deg, largest first: grid points whose nearest
  // angle is a local maximum (none larger within 1.5 spacings), each outside the caps of the larger
  // gaps returned. With no sample: the one cap {pole, 180}.
  std::vector<CoverageGap> Gaps(int k, double min_deg) const;

 private:
  CoverageOptions options_;
  std::vector<Eigen::Vector3d> grid_;
  std::vector<double> nearest_cos_;  // per grid point: cosine of the angle to its nearest sample
  std::vector<Eigen::Vector3d> samples_;
};

// The slow, obviously correct reference for max_gap_deg(): a latitude-longitude sweep of the upper
// hemisphere every `step_deg` (horizon and pole included), each point against every sample. 180
// with no sample. Its own error is below step_deg.
double BruteForceMaxGapDeg(const std::vector<Eigen::Vector3d>& samples, double step_deg);

// Azimuth (degrees, from +x towards +y) and elevation (degrees over the hemisphere's equator) of
// a hemisphere direction, for hints a person can follow.
Eigen::Vector2d AzimuthElevationDeg(const Eigen::Vector3d& dir);

// Lambert azimuthal equal-area projection with the pole at the centre and the horizon on the unit
// circle: (x, y) / sqrt(1 + z) for a unit `dir`. Areas scale by 1/2 (the disk's π is the
// hemisphere's 2π). Defined for z > -1; the lower hemisphere lands outside the unit disk.
Eigen::Vector2d HemisphereToDisk(const Eigen::Vector3d& dir);
// The inverse, for |p| <= sqrt(2): the unit disk is the upper hemisphere.
Eigen::Vector3d DiskToHemisphere(const Eigen::Vector2d& p);

// What the coverage plot shows.
struct CoveragePlotInput {
  std::string title;                    // top line, e.g. the input's name
  std::string frame;                    // the directions' frame, e.g. "RTI (x right, y up)"
  std::vector<Eigen::Vector3d> dirs;    // samples, unit, z up
  std::vector<double> dir_std_deg;      // per sample σ; negative or missing: unknown (grey)
  std::vector<CoverageGap> gaps;        // outlined and labelled, largest first
  double max_gap_deg = 0;               // as HemisphereCoverage::max_gap_deg()
  double covered_sr = 0;                // as HemisphereCoverage::covered_sr()
  double covered_within_deg = 0;        // the options' threshold, for the legend
  double zone_sr = 2 * M_PI;            // as HemisphereCoverage::zone_sr()
  double min_elevation_deg = 0;         // the zone's lower edge (drawn when > 0)
  std::map<std::string, int> rejected;  // rejected frames by reason
  int image_px = 800;                   // width of the PNG
};

// The plot input of a coverage: its samples, up to `gaps` gaps of radius >= covered_within_deg,
// and its figures (title, frame, σ and rejections left for the caller).
CoveragePlotInput PlotInputOf(const HemisphereCoverage& coverage, int gaps);

// Draws the hemisphere in the equal-area projection (x right, y up): rim and 30/60 deg elevation
// circles, azimuth labels, the samples coloured by σ with a colour bar, the gaps outlined with
// their radius, and a text block of the figures. Writes a PNG atomically; IoError on failure.
Status RenderCoveragePlot(const CoveragePlotInput& in, const std::string& png_path);

}  // namespace pif
