// SPDX-License-Identifier: MIT
// Mass properties of the cheetah's capsules: MuJoCo's capsule inertia (a cylinder and two
// hemispheres), uniform density scaled to the total mass, parallel axes to each body's
// centre of mass.
#include "cheetah_figures.h"

#include <cmath>
#include <numbers>

namespace xplore::bullet {
namespace {

double capsule_volume(const Capsule& c) {
  const double r = kRadius;
  return std::numbers::pi * r * r * 2.0 * c.half_length + 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// adds a capsule of this mass to a body's properties taken about the body origin
// (accumulated second moments; centred afterwards)
struct Accumulator {
  double mass = 0, mx = 0, mz = 0;
  double ixx = 0, iyy = 0, izz = 0, ixz = 0;  // about the body origin

  void add(const Capsule& c, double mass_of_capsule) {
    const double r = kRadius, h = 2.0 * c.half_length, m = mass_of_capsule;
    // MuJoCo's split: the hemispheres' share of the mass is their share of the volume
    const double sphere_mass = m * 4.0 * r / (4.0 * r + 3.0 * h);
    const double cylinder_mass = m - sphere_mass;
    double transverse = cylinder_mass * (3.0 * r * r + h * h) / 12.0;
    double axial = cylinder_mass * r * r / 2.0;
    const double sphere_inertia = 2.0 * sphere_mass * r * r / 5.0;
    transverse += sphere_inertia + sphere_mass * h * (3.0 * r + 2.0 * h) / 8.0;
    axial += sphere_inertia;
    // the capsule's axis u = (sin tilt, 0, cos tilt); I = t (1 - u u^T) + a u u^T
    const double ux = std::sin(c.tilt), uz = std::cos(c.tilt);
    const double cxx = transverse + (axial - transverse) * ux * ux;
    const double czz = transverse + (axial - transverse) * uz * uz;
    const double cxz = (axial - transverse) * ux * uz;
    // parallel axes to the body origin (ixz here is the tensor entry, -sum m x z)
    ixx += cxx + m * c.z * c.z;
    izz += czz + m * c.x * c.x;
    ixz += cxz - m * c.x * c.z;
    iyy += transverse + m * (c.x * c.x + c.z * c.z);
    mass += m;
    mx += m * c.x;
    mz += m * c.z;
  }

  MassProperties centred() const {
    MassProperties p;
    p.mass = mass;
    p.cx = mx / mass;
    p.cz = mz / mass;
    p.ixx = ixx - mass * p.cz * p.cz;
    p.izz = izz - mass * p.cx * p.cx;
    p.ixz = ixz + mass * p.cx * p.cz;
    p.iyy = iyy - mass * (p.cx * p.cx + p.cz * p.cz);
    return p;
  }
};

}  // namespace

std::array<MassProperties, 7> mass_properties() {
  double volume = capsule_volume(kTorsoCapsule) + capsule_volume(kHeadCapsule);
  for (const Segment& s : kSegments) volume += capsule_volume(s.capsule);
  const double density = kTotalMass / volume;
  std::array<MassProperties, 7> out;
  Accumulator torso;
  torso.add(kTorsoCapsule, density * capsule_volume(kTorsoCapsule));
  torso.add(kHeadCapsule, density * capsule_volume(kHeadCapsule));
  out[0] = torso.centred();
  for (std::size_t i = 0; i < kSegments.size(); ++i) {
    Accumulator a;
    a.add(kSegments[i].capsule, density * capsule_volume(kSegments[i].capsule));
    out[i + 1] = a.centred();
  }
  return out;
}

}  // namespace xplore::bullet
