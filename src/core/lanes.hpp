#pragma once
// Lane types for code that runs either on one value (double) or on a SIMD
// batch of values (Lanes: as many doubles as the target's vector registers
// hold, 4 with AVX2, 8 with AVX-512). The contact law is written once against the helpers
// below; instantiated with double it is the ordinary scalar code.
//
// Every helper maps to correctly rounded IEEE operations on each lane (no
// fused multiply-add, see CMakeLists.txt), so a contact gives the same bits
// whether it went through the scalar or the batched path.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <experimental/simd>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "core/vec3.hpp"

namespace demix {

namespace stdx = std::experimental;

using Lanes = stdx::native_simd<double>;
using LaneMask = Lanes::mask_type;
inline constexpr std::size_t kLanes = Lanes::size();

template <class T>
struct MaskOf {
  using type = typename T::mask_type;
};
template <>
struct MaskOf<double> {
  using type = bool;
};
template <class T>
using Mask = typename MaskOf<T>::type;

// select(m, a, b): a where m holds, b elsewhere. Always inlined: GCC 12 made
// the vector form an out-of-line call in the contact law, its arguments and
// result passed through memory, in the sliding branch that most batches take
// (5 % of a dense-bed run).
[[gnu::always_inline]] inline double select(bool m, double a, double b) { return m ? a : b; }
[[gnu::always_inline]] inline Lanes select(const LaneMask& m, const Lanes& a, Lanes b) {
  stdx::where(m, b) = a;
  return b;
}

template <class T, class M>
[[gnu::always_inline]] inline Vec3T<T> select(const M& m, const Vec3T<T>& a, const Vec3T<T>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

inline bool any_lane(bool m) { return m; }
inline bool any_lane(const LaneMask& m) { return stdx::any_of(m); }
inline bool all_lanes(bool m) { return m; }
inline bool all_lanes(const LaneMask& m) { return stdx::all_of(m); }

inline double lane_sqrt(double v) { return std::sqrt(v); }
inline Lanes lane_sqrt(const Lanes& v) {
#if defined(__AVX512F__)
  // The masked form: stdx::sqrt's _mm512_sqrt_pd fills with an undefined
  // vector, which trips GCC 12's -Wuninitialized. Same instruction.
  return Lanes(_mm512_mask_sqrt_pd(__m512d(v), __mmask8(0xff), __m512d(v)));
#else
  return stdx::sqrt(v);
#endif
}
inline double lane_abs(double v) { return std::fabs(v); }
inline Lanes lane_abs(const Lanes& v) { return stdx::abs(v); }
// std::min's rule, b < a ? b : a, on every lane.
inline double lane_min(double a, double b) { return std::min(a, b); }
inline Lanes lane_min(const Lanes& a, const Lanes& b) { return select(b < a, b, a); }

// The vectors *at(0), ..., *at(kLanes - 1) as three lane vectors. With AVX2
// each vector is one masked load (the fourth double is not read, so the last
// element of an array is safe) and each four are transposed in registers: a
// third of the instructions of element-wise loads. With AVX-512's eight
// lanes, two such quartets make the two halves of each lane vector.
#if defined(__AVX2__)
struct Quartet {
  __m256d x, y, z;
};
template <class At>
[[gnu::always_inline]] inline Quartet load_quartet(At at, std::size_t first) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  const __m256d a0 = _mm256_maskload_pd(&at(first)->x, xyz), a1 = _mm256_maskload_pd(&at(first + 1)->x, xyz);
  const __m256d a2 = _mm256_maskload_pd(&at(first + 2)->x, xyz), a3 = _mm256_maskload_pd(&at(first + 3)->x, xyz);
  const __m256d xz01 = _mm256_unpacklo_pd(a0, a1), y01 = _mm256_unpackhi_pd(a0, a1);
  const __m256d xz23 = _mm256_unpacklo_pd(a2, a3), y23 = _mm256_unpackhi_pd(a2, a3);
  return {_mm256_permute2f128_pd(xz01, xz23, 0x20), _mm256_permute2f128_pd(y01, y23, 0x20),
          _mm256_permute2f128_pd(xz01, xz23, 0x31)};
}
#endif

// (Chosen by the preprocessor, not `if constexpr`: the lane count does not
// depend on At, so clang checks both branches.)
template <class At>
[[gnu::always_inline]] inline Vec3T<Lanes> gather_lanes(At at) {
#if defined(__AVX512F__)
  static_assert(kLanes == 8);
  const Quartet lo = load_quartet(at, 0), hi = load_quartet(at, 4);
  // Concatenated by a shuffle, not _mm512_insertf64x4, whose undefined
  // filler trips GCC 12's -Wuninitialized.
  auto join = [](__m256d a, __m256d b) { return Lanes(__m512d(__builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7))); };
  return {join(lo.x, hi.x), join(lo.y, hi.y), join(lo.z, hi.z)};
#elif defined(__AVX2__)
  static_assert(kLanes == 4);
  const Quartet q = load_quartet(at, 0);
  return {Lanes(q.x), Lanes(q.y), Lanes(q.z)};
#else
  return {Lanes([&](auto l) { return at(l)->x; }), Lanes([&](auto l) { return at(l)->y; }),
          Lanes([&](auto l) { return at(l)->z; })};
#endif
}

// The inverse of gather_lanes: lanes 0 .. count-1 of v written to *at(0),
// ..., *at(count - 1). Transposed in registers, four lanes at a time, and each
// vector written as two doubles plus one: a third of the instructions of
// writing every element from memory.
template <class At>
[[gnu::always_inline]] inline void scatter_lanes(const Vec3T<Lanes>& v, At at, std::size_t count) {
#if defined(__AVX2__)
  auto quartet = [&](__m256d x, __m256d y, __m256d z, std::size_t first) {
    const __m256d xy02 = _mm256_unpacklo_pd(x, y), xy13 = _mm256_unpackhi_pd(x, y);
    const __m256d zz02 = _mm256_unpacklo_pd(z, z), zz13 = _mm256_unpackhi_pd(z, z);
    const __m256d q[4] = {_mm256_permute2f128_pd(xy02, zz02, 0x20), _mm256_permute2f128_pd(xy13, zz13, 0x20),
                          _mm256_permute2f128_pd(xy02, zz02, 0x31), _mm256_permute2f128_pd(xy13, zz13, 0x31)};
    for (std::size_t l = 0; l < 4 && first + l < count; ++l) {
      double* out = &at(first + l)->x;
      _mm_storeu_pd(out, _mm256_castpd256_pd128(q[l]));
      _mm_store_sd(out + 2, _mm256_extractf128_pd(q[l], 1));
    }
  };
#endif
#if defined(__AVX512F__)
  // Halves by a shuffle, not _mm512_extractf64x4_pd, whose undefined filler
  // trips GCC 12's -Wuninitialized.
  const __m512d x = __m512d(v.x), y = __m512d(v.y), z = __m512d(v.z);
  auto low = [](__m512d a) { return __m256d(__builtin_shufflevector(a, a, 0, 1, 2, 3)); };
  auto high = [](__m512d a) { return __m256d(__builtin_shufflevector(a, a, 4, 5, 6, 7)); };
  quartet(low(x), low(y), low(z), 0);
  if (count > 4) quartet(high(x), high(y), high(z), 4);
#elif defined(__AVX2__)
  quartet(__m256d(v.x), __m256d(v.y), __m256d(v.z), 0);
#else
  for (std::size_t l = 0; l < count; ++l) *at(l) = {v.x[l], v.y[l], v.z[l]};
#endif
}

}  // namespace demix
