#pragma once
// The natural logarithm and the exponential on every lane of a Lanes vector
// (core/lanes.hpp), for the superquadric gauges on lanes (shape/
// growth_lanes.cpp), whose powers |t|^p = exp(p log t) the library's pow
// can only take one lane at a time; and the binomial series by which a power
// near a known one is taken (BinomialSeries, at the end).
//
// Both reduce the argument by the binary exponent and sum a short series,
// the scheme of Cody & Waite (Software Manual for the Elementary Functions,
// 1980) and of fdlibm's e_log.c and e_exp.c (Sun, 1993), written with
// Taylor coefficients rather than minimax ones:
//   log x = e ln 2 + 2 atanh(s),  x = 2^e m, m in [sqrt(1/2), sqrt(2)),
//           s = (m - 1) / (m + 1), |s| <= 0.1716, 2 atanh s = 2 s (1 + s^2/3 + s^4/5 + ...);
//   exp y = 2^k exp(r),  k = round(y / ln 2), r = y - k ln 2 (|r| <= ln 2 / 2),
//           exp r = sum of r^j / j! for j <= 13 (both series by Estrin's scheme),
// with ln 2 split in a part whose products with k are exact and a remainder
// (fdlibm's ln2_hi, ln2_lo). The truncated series terms are below 4e-17 of
// the result; tests/lane_math_test.cpp checks both against the library to a
// few units in the last place.
//
// Range: lane_log for x > 0 (x below the smallest normal double, zero
// included, gives -infinity: the powers of such x underflow anyway);
// lane_exp for y <= 709 (y below -708 gives 0: the smallest normal double is
// exp(-708.4), and the gauges need no subnormal powers).
#include <cstdint>

#include "core/lanes.hpp"

namespace demix {

namespace lane_math_detail {
using Doubles = double __attribute__((vector_size(sizeof(Lanes))));
using Bits = std::int64_t __attribute__((vector_size(sizeof(Lanes))));
inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 to 32 bits: k ln2_hi is exact for |k| < 2^20
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;  // ln 2 - ln2_hi
inline constexpr double kLog2E = 1.44269504088896338700e+00;
inline constexpr double kSqrt2 = 1.41421356237309514547e+00;
inline constexpr double kMinNormal = 2.2250738585072014e-308;
}  // namespace lane_math_detail

inline Lanes lane_log(const Lanes& x_lanes) {
  using namespace lane_math_detail;
  const Doubles x = static_cast<Doubles>(x_lanes);
#if defined(__AVX512F__)
  // The binary exponent and the mantissa in [1, 2) by one instruction each
  // (exact: the same numbers as the bit fields below for every normal x; the
  // others are masked at the end).
  // (The masked forms: the plain ones fill with an undefined vector, which
  // trips GCC 12's -Wuninitialized, as in lane_sqrt.)
  const __m512d xv = __m512d(x);
  Doubles m = (Doubles)_mm512_mask_getmant_pd(xv, 0xff, xv, _MM_MANT_NORM_1_2, _MM_MANT_SIGN_src);
  Doubles ed = (Doubles)_mm512_mask_getexp_pd(xv, 0xff, xv);
  const Bits big = m > kSqrt2;
  m = big ? m * 0.5 : m;
  ed = big ? ed + 1.0 : ed;
#else
  const Bits bits = (Bits)x;  // GCC vector casts reinterpret the bits
  Bits e = ((bits >> 52) & 0x7ff) - 1023;
  const Bits mantissa_bits = (bits & 0x000fffffffffffffLL) | 0x3ff0000000000000LL;
  Doubles m = (Doubles)mantissa_bits;  // in [1, 2)
  const Bits big = m > kSqrt2;
  m = big ? m * 0.5 : m;
  e = big ? e + 1 : e;
  const Doubles ed = __builtin_convertvector(e, Doubles);
#endif
  const Doubles f = m - 1.0;  // exact (Sterbenz)
  const Doubles s = f / (f + 2.0);
  const Doubles z = s * s;
  // (2 atanh s - 2 s) / (s z) = 2/3 + 2 z/5 + ... + 2 z^8/19, by Estrin's
  // scheme (pairs of terms, then pairs of pairs: a shorter chain of
  // dependent operations than Horner's, which is what a single call waits on).
  const Doubles z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const Doubles p01 = 2.0 / 3 + z * (2.0 / 5), p23 = 2.0 / 7 + z * (2.0 / 9);
  const Doubles p45 = 2.0 / 11 + z * (2.0 / 13), p67 = 2.0 / 15 + z * (2.0 / 17);
  const Doubles p = (p01 + z2 * p23) + z4 * (p45 + z2 * p67) + z8 * (2.0 / 19);
  Doubles r = ed * kLn2Hi + ((s * z * p + ed * kLn2Lo) + (s + s));
  const Doubles minus_inf = Doubles{} - __builtin_inf();
  r = x < kMinNormal ? minus_inf : r;
  return Lanes(r);
}

inline Lanes lane_exp(const Lanes& y_lanes) {
  using namespace lane_math_detail;
  Doubles y = static_cast<Doubles>(y_lanes);
  const Bits underflow = y < -708.0;
  y = underflow ? Doubles{} : y;
  // k = round(y / ln 2) by the shifter 1.5 * 2^52 (exact for |y / ln 2| < 2^51).
  constexpr double kShift = 6755399441055744.0;
  const Doubles kd = (y * kLog2E + kShift) - kShift;
  const Doubles r = (y - kd * kLn2Hi) - kd * kLn2Lo;
  // sum r^j / j!, j = 0 .. 13, by Estrin's scheme.
  const Doubles r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const Doubles c01 = 1.0 + r, c23 = 0.5 + r * (1.0 / 6), c45 = 1.0 / 24 + r * (1.0 / 120);
  const Doubles c67 = 1.0 / 720 + r * (1.0 / 5040), c89 = 1.0 / 40320 + r * (1.0 / 362880);
  const Doubles c1011 = 1.0 / 3628800 + r * (1.0 / 39916800), c1213 = 1.0 / 479001600 + r * (1.0 / 6227020800.0);
  const Doubles p = ((c01 + r2 * c23) + r4 * (c45 + r2 * c67)) + r8 * ((c89 + r2 * c1011) + r4 * c1213);
#if defined(__AVX512F__)
  // p 2^k by one instruction, rounded as the product below is.
  Doubles out = (Doubles)_mm512_mask_scalef_pd(__m512d(p), 0xff, __m512d(p), __m512d(kd));
#else
  const Bits k = __builtin_convertvector(kd, Bits);
  const Bits scale_bits = (k + 1023) << 52;  // 2^k, k in [-1022, 1023]
  Doubles out = p * (Doubles)scale_bits;
#endif
  out = underflow ? Doubles{} : out;
  return Lanes(out);
}

// t^p on every lane for t in [0, 1] and p >= 1: exp(p log t), exactly 1 at
// t = 1 and 0 at t = 0.
inline Lanes lane_pow_unit(const Lanes& t, const Lanes& p) { return lane_exp(p * lane_log(t)); }

// (1 + d)^e - 1 on every lane by the binomial series to d^K, Horner's scheme
// on c[k] = C(e, k + 1): for a power known at t_0, t^e = t_0^e + t_0^e
// minus_one(d) with t = t_0 (1 + d), a few multiply-adds where exp(e log t)
// takes a division and some thirty operations. The caller bounds |d| so that
// the first term left out, C(e, K + 1) d^(K + 1), is below a double's
// rounding: binomial9_reach and kBinomial6RootReach below.
template <int K>
struct BinomialSeries {
  static_assert(K >= 1 && K <= 9);
  Lanes c[K];
  // c[k] = c[k-1] (e - k) / (k + 1), the division by a constant's reciprocal
  // (the coefficients' rounding, a few parts in 1e16, is that of the sum).
  static BinomialSeries of(const Lanes& e) {
    static constexpr double kInverse[9] = {1.0, 1.0 / 2, 1.0 / 3, 1.0 / 4, 1.0 / 5, 1.0 / 6, 1.0 / 7, 1.0 / 8, 1.0 / 9};
    BinomialSeries b;
    b.c[0] = e;
    for (int k = 1; k < K; ++k) b.c[k] = b.c[k - 1] * (e - k) * kInverse[k];
    return b;
  }
  Lanes minus_one(const Lanes& d) const {
    Lanes s = c[K - 1];
    for (int k = K - 2; k >= 0; --k) s = c[k] + d * s;
    return d * s;
  }
};

// The largest |d| for which BinomialSeries<9> leaves out less than 1.1e-20 of
// (1 + d)^e, by the exponent: 2^-6 for e up to 9 (C(e, 10) 2^-60 at most
// 1.03e-20, at e = 8.7), 2^-9 up to 18 (superquadric exponents n up to 20:
// C(18, 10) 2^-90 = 3.5e-23); none above (0: no d qualifies).
inline Lanes binomial9_reach(const Lanes& e) {
  return select(e <= 9, Lanes(0x1p-6), select(e <= 18, Lanes(0x1p-9), Lanes(0.0)));
}
// The same for BinomialSeries<6> and exponents in [0, 1/2] (roots 1/n, n >= 2):
// C(1/2, 7) 2^-70 = 1.8e-23.
inline constexpr double kBinomial6RootReach = 0x1p-10;

}  // namespace demix
