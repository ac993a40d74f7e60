// Fixed-size matrix shapes of the hot kernels (aba_kernels.hpp, core/lagrange/lagrange_kernels.hpp):
// 6 x N blocks (motion subspaces, U = IA S, a rank-N update's factor), N x N blocks (D, D^-1, sigma^-1)
// and N-vectors, N the joint's DOF count (or constraint rows) known at compile time.
#pragma once

#include <Eigen/Core>

namespace anthrodyn::kernels {

template <int N>
using Mat6N = Eigen::Matrix<double, 6, N>;
template <int N>
using MatNN = Eigen::Matrix<double, N, N>;
template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

}  // namespace anthrodyn::kernels
