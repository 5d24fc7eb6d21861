// SPDX-License-Identifier: MIT
// The planar cheetah's figures (Gym's v2 half_cheetah, REFERENCE.md section 4) and the
// mass properties that follow from its capsules, with no physics engine in sight: the
// Bullet model is built from these, and the tests compare them with MuJoCo's.
#pragma once

#include <array>

namespace xplore::bullet {

// A capsule in its body's frame: centre, tilt about y of its axis (the capsule's own axis
// is z before the tilt, MuJoCo's convention), half-length of the cylinder part.
struct Capsule {
  double x, z, tilt, half_length;
};

// One leg segment: its body origin in the parent body's frame (the hinge sits there,
// axis y), joint range, spring, damper, motor gear and capsule.
struct Segment {
  const char* name;
  int parent;  // index into the segments; -1 is the torso
  double x, z;
  double lower, upper;
  double damping, stiffness, gear;
  Capsule capsule;
};

inline constexpr double kRadius = 0.046;
inline constexpr double kTotalMass = 14.0;
inline constexpr double kArmature = 0.1;  // leg joints only
inline constexpr double kTorsoHeight = 0.7;
inline constexpr double kFriction = 0.4;
inline constexpr double kTimestep = 0.01;
inline constexpr int kFrameSkip = 5;
inline constexpr double kGravity = -9.81;

// the torso (fromto -0.5..0.5 along x: a capsule whose axis is x, tilt pi/2) and the head
inline constexpr Capsule kTorsoCapsule{0.0, 0.0, 1.5707963267948966, 0.5};
inline constexpr Capsule kHeadCapsule{0.6, 0.1, 0.87, 0.15};

// the action order: bthigh, bshin, bfoot, fthigh, fshin, ffoot
inline constexpr std::array<Segment, 6> kSegments{{
    {"bthigh", -1, -0.5, 0.0, -0.52, 1.05, 6.0, 240.0, 120.0, {0.1, -0.13, -3.8, 0.145}},
    {"bshin", 0, 0.16, -0.25, -0.785, 0.785, 4.5, 180.0, 90.0, {-0.14, -0.07, -2.03, 0.15}},
    {"bfoot", 1, -0.28, -0.14, -0.4, 0.785, 3.0, 120.0, 60.0, {0.03, -0.097, -0.27, 0.094}},
    {"fthigh", -1, 0.5, 0.0, -1.0, 0.7, 4.5, 180.0, 120.0, {-0.07, -0.12, 0.52, 0.133}},
    {"fshin", 3, -0.14, -0.24, -1.2, 0.87, 3.0, 120.0, 60.0, {0.065, -0.09, -0.6, 0.106}},
    {"ffoot", 4, 0.13, -0.18, -0.5, 0.5, 1.5, 60.0, 30.0, {0.045, -0.07, -0.6, 0.07}},
}};

// The mass properties of one rigid body (the torso with its head, or a leg segment) in
// its body frame: mass, centre of mass (x, z), and the inertia about the centre of mass
// in the x-z plane (ixx, izz, ixz) and about y (iyy). Densities are uniform and scaled so
// the whole cheetah weighs kTotalMass (MuJoCo's settotalmass), inertia as MuJoCo computes
// a capsule's (a cylinder and two hemispheres).
struct MassProperties {
  double mass = 0, cx = 0, cz = 0;
  double ixx = 0, iyy = 0, izz = 0, ixz = 0;
};

// body 0 is the torso with its head, 1..6 the segments in kSegments order
std::array<MassProperties, 7> mass_properties();

}  // namespace xplore::bullet
