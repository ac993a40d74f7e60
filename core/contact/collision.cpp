#include "core/contact/collision.hpp"

#include <cmath>

namespace anthrodyn {

Vec3 WorldShape::halfExtent() const {
  // Along world axis i: sqrt(sum_j (R_ij a_j)^2).
  Vec3 e;
  for (int i = 0; i < 3; ++i) e[i] = R.row(i).transpose().cwiseProduct(a).norm();
  return e;
}

ContactGeometry shapeGroundContact(const WorldShape& s, const Ground& g) {
  const Vec3& n = g.normal;
  Vec3 deepest;  // s(-n)
  if (s.a.x() == s.a.y() && s.a.y() == s.a.z()) {
    deepest = s.c - std::abs(s.a.x()) * n;  // a sphere: Q n / h(n) = |a| n (the feet's contact spheres)
  } else {
    // Q n and h(n) = sqrt(n^T Q n) without forming Q = R diag(a^2) R^T: with m = R^T n (n in
    // the shape's axes), Q n = R (a^2 m) and n^T Q n = m . (a^2 m).
    const Vec3 m = s.R.transpose() * n;
    const Vec3 a2m = s.a.cwiseAbs2().cwiseProduct(m);
    const Vec3 Qn = s.R * a2m;
    deepest = s.c - Qn / std::sqrt(m.dot(a2m));
  }
  const double phi = g.distance(deepest);
  ContactGeometry out;
  out.depth = -phi;
  out.normal = n;
  out.point = deepest - 0.5 * phi * n;  // midway between the deepest point and the plane
  return out;
}

namespace {

/// An orthonormal pair spanning the plane perpendicular to the unit vector n.
void tangentBasis(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 ax = std::abs(n.x()) < 0.57 ? Vec3::UnitX() : (std::abs(n.y()) < 0.57 ? Vec3::UnitY() : Vec3::UnitZ());
  e1 = n.cross(ax).normalized();
  e2 = n.cross(e1);
}

/// The overlap f(n) = n . d + h_A(n) + h_B(n) (d = c_A - c_B; h_B(-n) = h_B(n) for a centred
/// ellipsoid), with its gradient g and the Hessian H of the two support terms.
struct Overlap {
  const Mat3& QA;
  const Mat3& QB;
  const Vec3& d;
  double value(const Vec3& n) const { return n.dot(d) + std::sqrt(n.dot(QA * n)) + std::sqrt(n.dot(QB * n)); }
  double eval(const Vec3& n, Vec3& g, Mat3& H) const {
    const Vec3 qa = QA * n, qb = QB * n;
    const double ha = std::sqrt(n.dot(qa)), hb = std::sqrt(n.dot(qb));
    g = d + qa / ha + qb / hb;
    // Hessian of h(u) = sqrt(u^T Q u): Q / h - (Q u)(Q u)^T / h^3.
    H = QA / ha - qa * qa.transpose() / (ha * ha * ha) + QB / hb - qb * qb.transpose() / (hb * hb * hb);
    return n.dot(d) + ha + hb;
  }
};

}  // namespace

bool shapeShapeContact(const WorldShape& A, const WorldShape& B, double margin, ContactGeometry& out) {
  const Mat3 QA = A.Q(), QB = B.Q();
  const Vec3 d = A.c - B.c;
  const Overlap f{QA, QB, d};
  const double dist = d.norm();
  Vec3 n = dist > 1e-12 ? Vec3(-d / dist) : Vec3(Vec3::UnitZ());  // from A towards B
  Vec3 g;
  Mat3 H;
  double fn = f.eval(n, g, H);
  const double scale = A.a.maxCoeff() + B.a.maxCoeff();  // [m] the size the tolerances refer to
  int it = 0;
  for (; it < 40; ++it) {
    if (fn < -margin) return false;  // a separating direction with a gap beyond the margin
    Vec3 e1, e2;
    tangentBasis(n, e1, e2);
    const double g1 = e1.dot(g), g2 = e2.dot(g);
    if (std::hypot(g1, g2) <= 1e-13 * scale) break;
    // Riemannian Newton step on the unit sphere: Hessian in the tangent plane minus f (the
    // sphere's curvature term, n . grad f = f for a 1-homogeneous function).
    const double h11 = e1.dot(H * e1) - fn, h22 = e2.dot(H * e2) - fn, h12 = e1.dot(H * e2);
    const double det = h11 * h22 - h12 * h12;
    double s1, s2;
    if (h11 > 0.0 && det > 0.0) {
      s1 = -(h22 * g1 - h12 * g2) / det;
      s2 = -(h11 * g2 - h12 * g1) / det;
    } else {  // not convex here: a gradient step of the size the curvature suggests
      const double c = std::max(std::abs(h11) + std::abs(h22), 1e-3 * scale);
      s1 = -g1 / c;
      s2 = -g2 / c;
    }
    const double len = std::hypot(s1, s2);
    if (len > 0.5) {  // at most ~30 degrees per step
      s1 *= 0.5 / len;
      s2 *= 0.5 / len;
    }
    // Backtracking: accept the first step (halving) that does not increase f.
    Vec3 trial = n;
    double ft = fn;
    bool moved = false;
    for (int k = 0; k < 30; ++k) {
      trial = (n + s1 * e1 + s2 * e2).normalized();
      ft = f.value(trial);
      if (ft <= fn) {
        moved = true;
        break;
      }
      s1 *= 0.5;
      s2 *= 0.5;
    }
    if (!moved) break;  // at the minimum to rounding
    n = trial;
    fn = f.eval(n, g, H);
  }
  if (fn < -margin) return false;
  const Vec3 qa = QA * n, qb = QB * n;
  const Vec3 wA = A.c + qa / std::sqrt(n.dot(qa));  // A's deepest point towards B
  const Vec3 wB = B.c - qb / std::sqrt(n.dot(qb));  // B's deepest point towards A
  out.point = 0.5 * (wA + wB);
  out.normal = -n;  // B pushes A away from B
  out.depth = fn;
  out.iterations = it;
  return true;
}

}  // namespace anthrodyn
