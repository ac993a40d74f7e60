// Shared helpers for the tests.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/anthrodyn.hpp"

namespace anthrodyn::test {

/// Relative difference ||a - b|| / max(1, ||a||, ||b||).
double relDiff(const VecX& a, const VecX& b);
double relDiff(const MatX& a, const MatX& b);
VecX randomVector(std::mt19937& rng, int n, double scale = 1.0);
/// n flags, m of them (at random places) 1: a random subset of DOFs.
std::vector<char> randomSubset(std::mt19937& rng, int n, int m);
/// Path below the source tree.
std::string sourcePath(const std::string& rel);
/// The message of the std::invalid_argument f throws, or "(no error)".
std::string errorMessage(const std::function<void()>& f);
/// The whole file at path ("" if it cannot be read).
std::string readText(const std::string& path);
/// s with the first `from` replaced by `to` (a test failure if `from` is not in s).
std::string replaced(std::string s, const std::string& from, const std::string& to);
/// Root mean square of the entries.
double rms(const MatX& x);

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

}  // namespace anthrodyn::test
