#include "core/contact/ground.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace anthrodyn {

namespace {
std::string num(double x) { return std::to_string(x); }
}  // namespace

Ground checkedGround(const Ground& g) {
  if (!std::isfinite(g.height)) throw std::invalid_argument("ground height = " + num(g.height) + " m: must be finite");
  if (!g.normal.allFinite()) throw std::invalid_argument("ground normal: all three components must be finite");
  const double len = g.normal.norm();
  // A normal whose length squares to a denormal cannot be normalised without losing it.
  if (!(len > 1e-150))
    throw std::invalid_argument("ground normal (" + num(g.normal.x()) + ", " + num(g.normal.y()) + ", " +
                                num(g.normal.z()) + "): must have non-zero length");
  if (!std::isfinite(g.friction) || g.friction < 0.0)
    throw std::invalid_argument("ground friction coefficient mu = " + num(g.friction) + ": must be finite and >= 0");
  if (!(g.restitution >= 0.0 && g.restitution <= 1.0))
    throw std::invalid_argument("ground restitution e = " + num(g.restitution) + ": must be in [0, 1]");
  Ground out = g;
  out.normal = g.normal / len;
  return out;
}

}  // namespace anthrodyn
