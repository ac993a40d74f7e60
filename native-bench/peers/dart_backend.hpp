// The DART side of peer_dart.cpp, behind an interface without Eigen or anthrodyn types.
//
// Why: anthrodyn is compiled with -march=x86-64-v3 (AVX), Debian's DART without it. Eigen's
// fixed-size types (Isometry3d, Matrix6d inside dart::dynamics::Inertia, ...) are 32-byte
// aligned under AVX and 16-byte aligned otherwise, so DART's headers describe different
// struct layouts in an AVX translation unit than in libdart (it crashed in DartLoader).
// dart_backend.cpp is therefore compiled with DART's own flags (no -march) and only plain
// doubles, ints and strings cross this interface.
#pragma once

#include <memory>
#include <string>

namespace anthrodyn::peers::dart_backend {

class Skeleton {
 public:
  /// Parse URDF text with dart::utils::DartLoader; the root link gets a FreeJoint
  /// (floating) or a WeldJoint. Throws std::runtime_error on failure.
  Skeleton(const std::string& urdf_text, bool floating);
  ~Skeleton();
  Skeleton(const Skeleton&) = delete;
  Skeleton& operator=(const Skeleton&) = delete;

  int numDofs() const;
  /// Index in DART's generalized vectors of the DOF of the 1-DOF joint `name`, or -1.
  int dofOfJoint(const std::string& name) const;
  /// First DOF index of the root joint if it is a FreeJoint, else -1.
  int freeRootDof() const;
  void setGravity(const double g[3]);
  /// FreeJoint coordinates [log(R); p] of the pose R (row-major 3x3, body -> world), p.
  static void freeJointPositions(const double R_rowmajor[9], const double p[3], double out[6]);
  /// Copy into DART's generalized vectors (size numDofs()).
  void setForces(const double* tau);
  void setPositionsVelocities(const double* q, const double* v);
  void computeForwardDynamics();
  void accelerations(double* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthrodyn::peers::dart_backend
