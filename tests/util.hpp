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

}  // namespace anthrodyn::test
