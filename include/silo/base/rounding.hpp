// silo/base/rounding.hpp - std::lround of a float, inline.
//
// What: round_to_long(x) returns exactly what std::lround(x) returns (halves
//   away from zero) for every float: for |x| < 2^23 the integer part and the
//   fraction are both exact in float, so one compare decides; beyond that (and
//   for NaN and infinities) it asks std::lround itself.  WHY: std::lround is a
//   call into libm that the compiler cannot inline; the chamfer grid rounds
//   every one of its cells and every contour step with it, which was 4% of the
//   chain's instructions (callgrind, BENCHMARKS.md, issue 18's speed).
// Memory: none.  Errors: none.
#pragma once

#include <cmath>

namespace silo {

inline long round_to_long(float x) noexcept {
    if (!(std::fabs(x) < 8388608.0f)) return std::lround(x); // 2^23: every such float is an integer
    const long t = static_cast<long>(x);                       // toward zero, exact
    const float f = x - static_cast<float>(t);                 // exact: a multiple of x's ulp, below 1
    return f >= 0.5f ? t + 1 : (f <= -0.5f ? t - 1 : t);
}

} // namespace silo
