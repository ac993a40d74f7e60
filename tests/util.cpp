#include "tests/util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace anthrodyn::test {

double relDiff(const VecX& a, const VecX& b) {
  return (a - b).norm() / std::max({1.0, a.norm(), b.norm()});
}

double relDiff(const MatX& a, const MatX& b) {
  return (a - b).norm() / std::max({1.0, a.norm(), b.norm()});
}

VecX randomVector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> U(-scale, scale);
  VecX x(n);
  for (int k = 0; k < n; ++k) x[k] = U(rng);
  return x;
}

std::vector<char> randomSubset(std::mt19937& rng, int n, int m) {
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<char> mask(n, 0);
  for (int k = 0; k < m; ++k) mask[perm[k]] = 1;
  return mask;
}

std::string sourcePath(const std::string& rel) { return std::string(ANTHRODYN_SOURCE_DIR) + "/" + rel; }

std::string errorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

double rms(const MatX& x) { return std::sqrt(x.squaredNorm() / static_cast<double>(x.size())); }

}  // namespace anthrodyn::test
