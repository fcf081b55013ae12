#pragma once
// Eight doubles as one value (GCC/Clang vector extension): one 512-bit register, or two 256-bit
// ones without AVX-512. Used by Core<N> for N ≤ 8, whose matrix columns are padded to 8.

#include <cstring>

// No function takes or returns a V8 by value (loads write through a reference, zero is V8{}):
// without AVX-512 (non-native builds) GCC's -Wpsabi diagnostics on 64-byte vector arguments and
// return values are not reliably silenced by a pragma and break -Werror builds. The helpers are
// inline, so the references cost nothing.

namespace baton::qp::detail {

typedef double V8 __attribute__((vector_size(64)));

inline void load8(V8& v, const double* p) noexcept {
  std::memcpy(&v, p, sizeof v);
}

inline void store8(double* p, const V8& v) noexcept {
  std::memcpy(p, &v, sizeof v);
}

[[nodiscard]] inline double sum8(const V8& v) noexcept {
  return ((v[0] + v[4]) + (v[1] + v[5])) + ((v[2] + v[6]) + (v[3] + v[7]));
}

}  // namespace baton::qp::detail
