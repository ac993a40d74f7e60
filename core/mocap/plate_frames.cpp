#include "core/mocap/plate_frames.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/mocap/savitzky_golay.hpp"

namespace anthrodyn {

namespace {

/// Integral of the piecewise-linear interpolant of (t, y) over [a, b] (inside [t0, tN]).
Eigen::Matrix<double, 6, 1> integrate(const VecX& t, const MatX& y, double a, double b) {
  Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
  const int n = static_cast<int>(t.size());
  int i = static_cast<int>(std::upper_bound(t.data(), t.data() + n, a) - t.data()) - 1;
  i = std::max(0, std::min(i, n - 2));
  for (; i < n - 1 && t[i] < b; ++i) {
    const double lo = std::max(a, t[i]), hi = std::min(b, t[i + 1]);
    if (hi <= lo) continue;
    const double h = t[i + 1] - t[i];
    auto at = [&](double x) -> Eigen::Matrix<double, 6, 1> {
      const double u = (x - t[i]) / h;
      return ((1.0 - u) * y.row(i) + u * y.row(i + 1)).transpose();
    };
    s += 0.5 * (hi - lo) * (at(lo) + at(hi));
  }
  return s;
}

}  // namespace

PlateFrames resamplePlates(const ForcePlateData& d, int N, double dt, int first_frame, double offset, const Mat3& W,
                           double scale, int half_width, int order) {
  if (!(dt > 0.0) || N < 1) throw std::invalid_argument("resamplePlates: need N >= 1 frames and dt > 0");
  PlateFrames out;
  const int ns = static_cast<int>(d.time.size());
  if (ns < 2) throw std::invalid_argument(d.source + ": force plates need at least 2 samples, found " + std::to_string(ns));
  const double t0 = d.time[0], t1 = d.time[ns - 1];
  int any = 0;
  for (const ForcePlate& p : d.plates) {
    // 1. Wrench about the lab origin, per sample.
    MatX w(ns, 6);
    for (int k = 0; k < ns; ++k) {
      const Vec3 F = p.force.row(k).transpose(), c = p.cop.row(k).transpose(), T = p.torque.row(k).transpose();
      w.block<1, 3>(k, 0) = (c.cross(F) + T).transpose();
      w.block<1, 3>(k, 3) = F.transpose();
    }
    // 2. Mean over each frame's interval.
    MatX f = MatX::Zero(N, 6);
    std::vector<char> cov(N, 0);
    for (int k = 0; k < N; ++k) {
      const double tc = (first_frame + k) * dt + offset, a = tc - 0.5 * dt, b = tc + 0.5 * dt;
      if (a < t0 - 1e-9 * dt || b > t1 + 1e-9 * dt) continue;
      cov[k] = 1;
      f.row(k) = integrate(d.time, w, std::max(a, t0), std::min(b, t1)).transpose() / (std::min(b, t1) - std::max(a, t0));
    }
    // 3. Savitzky-Golay smoothing over each covered run.
    MatX g = f;
    for (int k = 0; k < N;) {
      if (!cov[k]) {
        ++k;
        continue;
      }
      int e = k;
      while (e < N && cov[e]) ++e;
      const int len = e - k, m = std::min(half_width, (len - 1) / 2);
      if (m >= 1 && 2 * m + 1 >= order + 1) {
        const SavitzkyGolay sg(m, order, dt);
        const int n = sg.windowSize();
        for (int i = k; i < e; ++i) {
          const int s0 = std::max(k, std::min(i - m, e - n));
          g.row(i).setZero();
          for (int j = 0; j < n; ++j) g.row(i) += sg.weight(0, i - s0, j) * f.row(s0 + j);
        }
      }
      any += len;
      k = e;
    }
    // 4. Lab -> world.
    MatX ww(N, 6);
    for (int k = 0; k < N; ++k) {
      ww.block<1, 3>(k, 0) = (scale * (W * g.block<1, 3>(k, 0).transpose())).transpose();  // moment: lengths scale by s
      ww.block<1, 3>(k, 3) = (W * g.block<1, 3>(k, 3).transpose()).transpose();
    }
    out.names.push_back(p.name);
    out.wrench.push_back(std::move(ww));
    out.covered.push_back(std::move(cov));
  }
  if (any == 0) {
    std::ostringstream o;
    o << d.source << ": the force plates cover t = " << t0 << " .. " << t1 << " s, the motion's frames " << first_frame * dt + offset
      << " .. " << (first_frame + N - 1) * dt + offset << " s (plate time, offset " << offset << " s): no frame in common";
    throw std::invalid_argument(o.str());
  }
  return out;
}

}  // namespace anthrodyn
