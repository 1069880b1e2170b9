#pragma once
// Analytic ray intersections for the synthetic scene: sphere, box turned about z, height-field
// relief, capsule (the forearm) and the table rectangle. Table frame, metres; rays have unit
// directions and hits are reported for t in (t_min, t_max).

#include <Eigen/Core>

#include "synth/scene.h"

namespace pif {

// A ray o + t d with |d| = 1.
struct Ray {
  Eigen::Vector3d o;
  Eigen::Vector3d d;
};

// The nearest hit: distance along the ray and the outward unit normal at it.
struct PrimHit {
  double t = 0.0;
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
};

// Each returns true and fills `hit` for the nearest intersection with t in (t_min, t_max).
bool IntersectSphere(const Ray& ray, const Eigen::Vector3d& center, double radius, double t_min,
                     double t_max, PrimHit* hit);
bool IntersectBox(const Ray& ray, const BoxObject& box, double t_min, double t_max, PrimHit* hit);
bool IntersectRelief(const Ray& ray, const ReliefObject& relief, double t_min, double t_max,
                     PrimHit* hit);
bool IntersectCapsule(const Ray& ray, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double radius, double t_min, double t_max, PrimHit* hit);
bool IntersectTable(const Ray& ray, const Table& table, double t_min, double t_max, PrimHit* hit);

// Height of a relief above the table at table position xy (base + bumps; outside: 0).
double ReliefHeight(const ReliefObject& relief, const Eigen::Vector2d& xy_in_table);
// Highest point of a relief above the table.
double ReliefTop(const ReliefObject& relief);

// A bounding sphere (centre, radius) of each kind of object.
struct Bound {
  Eigen::Vector3d center;
  double radius;
};
Bound BoundOf(const SphereObject& s);
Bound BoundOf(const BoxObject& b);
Bound BoundOf(const ReliefObject& r);

// Distance from point p to the segment [a, b].
double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b);

}  // namespace pif
