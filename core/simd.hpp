// The lanes of the packed solver kernels (core/pack.hpp): a vector of `lanes` doubles, the widest the build's
// target has (8 with AVX-512, 4 with AVX, 2 otherwise: GCC's vector extension, so the portable build runs the same
// code two lanes at a time), and the few operations on it the kernels need.
//
// Every record the packed solve touches goes through these kernels, lane by lane the same operations whatever
// the lane and whatever the block's other lanes: a record's result is the same in any block, on any thread.
#pragma once

#include <cstdint>

namespace tribo::core::simd {

#if defined(__AVX512F__)
inline constexpr int lanes = 8;
#elif defined(__AVX__)
inline constexpr int lanes = 4;
#else
inline constexpr int lanes = 2;
#endif

using vdouble = double __attribute__((vector_size(8 * lanes), aligned(8 * lanes)));
using vlong = std::int64_t __attribute__((vector_size(8 * lanes), aligned(8 * lanes)));  // comparisons' masks

inline vdouble splat(double x) { return vdouble{} + x; }
inline vdouble load(const double* p) {  // `lanes` doubles from p (any alignment)
  vdouble v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, vdouble v) { __builtin_memcpy(p, &v, sizeof v); }
inline vdouble select(vlong mask, vdouble a, vdouble b) { return mask ? a : b; }  // a where mask, else b
inline vdouble max(vdouble a, vdouble b) { return a < b ? b : a; }  // std::max's: a when equal
inline vdouble min(vdouble a, vdouble b) { return b < a ? b : a; }  // std::min's
inline vdouble abs(vdouble a) { return a < 0.0 ? -a : a; }
inline bool any(vlong mask) {
  bool out = false;
  for (int l = 0; l < lanes; ++l) out = out || mask[l] != 0;
  return out;
}
inline double sum(vdouble v) {  // lanes added in lane order
  double s = 0.0;
  for (int l = 0; l < lanes; ++l) s += v[l];
  return s;
}

}  // namespace tribo::core::simd
