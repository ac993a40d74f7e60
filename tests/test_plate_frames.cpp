// Force plates onto the motion's frames (core/mocap/plate_frames.hpp): the box average over
// each frame, the Savitzky-Golay smoothing, coverage, the lab -> world map, and no overlap.
#include <gtest/gtest.h>

#include <cmath>

#include "core/mocap/plate_frames.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// One plate sampled at `rate` on [0, T]: F(t) = (a t, 0, 700 + b t^2), CoP fixed at c.
ForcePlateData quadraticPlate(double rate, double T, double a, double b, const Vec3& c) {
  const int n = static_cast<int>(std::lround(T * rate)) + 1;
  ForcePlateData d;
  d.source = "q.mot";
  d.time.resize(n);
  ForcePlate p;
  p.name = "fp";
  p.force.setZero(n, 3);
  p.cop.setZero(n, 3);
  p.torque.setZero(n, 3);
  for (int k = 0; k < n; ++k) {
    const double t = k / rate;
    d.time[k] = t;
    p.force.row(k) << a * t, 0, 700 + b * t * t;
    p.cop.row(k) = c.transpose();
  }
  d.plates.push_back(p);
  return d;
}

}  // namespace

TEST(PlateFrames, BoxAverageSmoothingAndCoverage) {
  const double dt = 0.01, rate = 1000;
  const Vec3 c(0.2, 0.0, 0.5);  // lab (Y up)
  const ForcePlateData d = quadraticPlate(rate, 1.0, 30.0, 40.0, c);
  const int N = 150;  // 1.5 s of frames: the last ones are past the record
  const PlateFrames pf = resamplePlates(d, N, dt, 0, 0.0, Mat3::Identity(), 1.0, 5, 5);
  ASSERT_EQ(pf.names.size(), 1u);
  int covered = 0;
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    const bool inside = t - dt / 2 >= 0 && t + dt / 2 <= 1.0 + 1e-12;
    EXPECT_EQ(pf.covered[0][k] != 0, inside) << k;
    if (!inside) continue;
    ++covered;
    // The box average of a quadratic over [t - dt/2, t + dt/2] is q(t) + b dt^2 / 12 (the
    // linear interpolant of 1 kHz samples adds b / (6 rate^2)); a degree-5 Savitzky-Golay
    // filter then passes the quadratic unchanged.
    const double fz = 700 + 40.0 * t * t + 40.0 * dt * dt / 12 + 40.0 / (6 * rate * rate);
    EXPECT_NEAR(pf.wrench[0](k, 5), fz, 1e-9) << k;
    EXPECT_NEAR(pf.wrench[0](k, 3), 30.0 * t, 1e-9) << k;
    // moment about the origin = c x F
    const Vec3 F = pf.wrench[0].row(k).segment(3, 3).transpose();
    EXPECT_LT((pf.wrench[0].row(k).segment(0, 3).transpose() - c.cross(F)).norm(), 1e-9) << k;
  }
  EXPECT_EQ(covered, 99);  // frames 1 .. 99: frame 0 and 100 stick out of [0, 1] s by half a frame
  // Lab -> world: rotation W and scale s: F -> W F, moment -> s W (c x F).
  Mat3 W;
  W << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const PlateFrames pw = resamplePlates(d, N, dt, 0, 0.0, W, 1.1, 5, 5);
  for (int k = 10; k < 90; k += 7) {
    EXPECT_LT((pw.wrench[0].row(k).segment(3, 3).transpose() - W * pf.wrench[0].row(k).segment(3, 3).transpose()).norm(), 1e-9);
    EXPECT_LT((pw.wrench[0].row(k).segment(0, 3).transpose() - 1.1 * W * pf.wrench[0].row(k).segment(0, 3).transpose()).norm(),
              1e-9);
  }
  // The frame clock: file frame first_frame + k at plate time (first + k) dt + offset.
  const PlateFrames po = resamplePlates(d, 50, dt, 20, -0.1, Mat3::Identity(), 1.0, 5, 5);
  EXPECT_NEAR(po.wrench[0](30, 3), pf.wrench[0](40, 3), 1e-9);
  // No frame in common: an error naming both ranges.
  try {
    resamplePlates(d, 10, dt, 0, 5.0, Mat3::Identity(), 1.0, 5, 5);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("q.mot: the force plates cover t = 0 .. 1 s"), std::string::npos) << e.what();
  }
}
