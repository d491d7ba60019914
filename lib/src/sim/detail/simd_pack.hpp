#pragma once
/// SimdPack: B xsimd batches of doubles used as one arithmetic type, so that a model's
/// scalar-generic kernels (ArcFootBiped::rhs and the like) run unchanged on B x width lanes. B > 1
/// gives the core B independent dependency chains to overlap: one right-hand side is a chain of
/// sincos polynomials and a division, latency-bound on a single batch.
#include <array>
#include <cstddef>
#include <type_traits>

#include <xsimd/xsimd.hpp>

namespace saunter::sim::detail {

template <int B, class Arch>
struct SimdPack {
  static_assert(B >= 1);
  using batch = xsimd::batch<double, Arch>;
  static constexpr int kWidth = static_cast<int>(batch::size);
  static constexpr int kLanes = B * kWidth;

  std::array<batch, B> v;

  // xsimd's log for AVX-512 is another algorithm (getexp/getmant) than for AVX2 and differs from it
  // in the last bit for about 1 input in 1,300; on AVX-512 it runs as AVX2's on each half, so that
  // the FMA targets give the same bits (tests/sim/simd_target_test.cpp). sin, cos and exp agree.
  static batch log_batch(batch x) {
#if XSIMD_WITH_AVX512F && XSIMD_WITH_FMA3_AVX2
    if constexpr (std::is_base_of_v<xsimd::avx512f, Arch>) {
      using Half = xsimd::batch<double, xsimd::fma3<xsimd::avx2>>;
      const __m512d w = x;
      const __m256d lo = xsimd::log(Half(_mm512_castpd512_pd256(w)));
      const __m256d hi = xsimd::log(Half(_mm512_extractf64x4_pd(w, 1)));
      return batch(_mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1));
    }
#endif
    return xsimd::log(x);
  }

  SimdPack() = default;
  // Implicit on purpose: the kernels mix double constants with the state (a0_ + a1_ * c1).
  SimdPack(double x) {  // NOLINT(google-explicit-constructor)
    for (auto& b : v) b = batch(x);
  }

  static SimdPack load(const double* p) {
    SimdPack r;
    for (int i = 0; i < B; ++i) r.v[static_cast<std::size_t>(i)] = batch::load_unaligned(p + i * kWidth);
    return r;
  }
  void store(double* p) const {
    for (int i = 0; i < B; ++i) v[static_cast<std::size_t>(i)].store_unaligned(p + i * kWidth);
  }

  template <class Op>
  static SimdPack map(const SimdPack& a, Op op) {
    SimdPack r;
    for (std::size_t i = 0; i < static_cast<std::size_t>(B); ++i) r.v[i] = op(a.v[i]);
    return r;
  }
  template <class Op>
  static SimdPack zip(const SimdPack& a, const SimdPack& b, Op op) {
    SimdPack r;
    for (std::size_t i = 0; i < static_cast<std::size_t>(B); ++i) r.v[i] = op(a.v[i], b.v[i]);
    return r;
  }

  // Hidden friends: found by argument-dependent lookup from the kernels' unqualified sin(x[0]),
  // and a double argument converts implicitly.
  friend SimdPack operator+(const SimdPack& a, const SimdPack& b) { return zip(a, b, [](batch x, batch y) { return x + y; }); }
  friend SimdPack operator-(const SimdPack& a, const SimdPack& b) { return zip(a, b, [](batch x, batch y) { return x - y; }); }
  friend SimdPack operator*(const SimdPack& a, const SimdPack& b) { return zip(a, b, [](batch x, batch y) { return x * y; }); }
  friend SimdPack operator/(const SimdPack& a, const SimdPack& b) { return zip(a, b, [](batch x, batch y) { return x / y; }); }
  friend SimdPack operator-(const SimdPack& a) { return map(a, [](batch x) { return -x; }); }
  // xsimd's own sin and cos (range-reduced polynomials, about 1 ulp), vectorised over the lanes.
  friend SimdPack sin(const SimdPack& a) { return map(a, [](batch x) { return xsimd::sin(x); }); }
  friend SimdPack cos(const SimdPack& a) { return map(a, [](batch x) { return xsimd::cos(x); }); }
  friend SimdPack log(const SimdPack& a) { return map(a, [](batch x) { return log_batch(x); }); }
  friend SimdPack exp(const SimdPack& a) { return map(a, [](batch x) { return xsimd::exp(x); }); }
  friend SimdPack abs(const SimdPack& a) { return map(a, [](batch x) { return xsimd::abs(x); }); }
  friend SimdPack max(const SimdPack& a, const SimdPack& b) { return zip(a, b, [](batch x, batch y) { return xsimd::max(x, y); }); }
};

}  // namespace saunter::sim::detail
