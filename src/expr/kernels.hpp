#pragma once
// Private: the evaluation kernels of the plan's instructions, one per instruction code, and the
// dispatch generated from the op table (src/expr/node.hpp). An op of the table without a kernel
// here does not compile ("use of deleted function kernel<Code::name>").
//
// A kernel reads its operands' values from the typed pools (s scalars, v vectors, r rotations,
// f frames) at the indices a[0..], writes its value at in.out, and, for each of its nc derivative
// columns k, writes its derivative block o[rows * k ..] from the operands' blocks d + c[nops * k +
// j] (a shared zero block where operand j does not depend on the column). nc is 0 for a values-only
// evaluation. Conventions: docs/expr.md.

#include <Eigen/Geometry>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>

#include "baton/expr/geometry.hpp"
#include "baton/expr/plan.hpp"
#include "expr/node.hpp"
#include "expr/so3.hpp"

namespace baton::expr::detail {

// Fused instruction forms, chosen by pattern at compile (plan.cpp):
//   frame_mul_const_r          F * C                            args (F)     aux0 = C (frame pool)
//   frame_mul_const_l          C * F                            args (F)     aux0 = C
//   frame_mul_rot_joint        F * frame(rot_axis(a, q))        args (F, q)  aux0 = a (vector pool)
//   frame_mul_const_rot_joint  (F * C) * frame(rot_axis(a, q))  args (F, q)  aux0 = C, aux1 = a
//   frame_mul_trans_joint      F * frame(d * a)                 args (F, d)  aux0 = a (vector pool)
//   frame_mul_inv_l            inverse(F1) * F2                 args (F1, F2)
//   rot_mul_inv_l              inverse(R1) * R2                 args (R1, R2)
//   rot_inv_mul_vec            inverse(R) * v                   args (R, v)
#define BATON_EXPR_FUSED(X)    \
  X(frame_mul_const_r)         \
  X(frame_mul_const_l)         \
  X(frame_mul_rot_joint)       \
  X(frame_mul_const_rot_joint) \
  X(frame_mul_trans_joint)     \
  X(frame_mul_inv_l)           \
  X(rot_mul_inv_l)             \
  X(rot_inv_mul_vec)

/// Instruction codes: the table's ops (same numbering as Op), then the fused forms.
enum class Code : std::uint16_t {
#define BATON_EXPR_CODE(name, ...) name,
  BATON_EXPR_OPS(BATON_EXPR_CODE) BATON_EXPR_FUSED(BATON_EXPR_CODE)
#undef BATON_EXPR_CODE
};

constexpr std::uint16_t code(Code c) noexcept {
  return static_cast<std::uint16_t>(c);
}
constexpr std::uint16_t code(Op op) noexcept {  // a table op (not a leaf)
  return static_cast<std::uint16_t>(op);
}
static_assert(code(Code::frame_mul_const_r) == code(Op::constant), "ops first, same numbering");

/// The plan's storage, as seen by one instruction.
struct Pools {
  double* s;
  Vector3* v;
  Matrix3* r;
  Frame* f;
  double* d;
  const std::int32_t* cmap;
  const std::int32_t* operands;  // value indices of n-ary ops
};

#define BATON_KERNEL_PARAMS                                                                        \
  [[maybe_unused]] const Instruction &in, [[maybe_unused]] double *s, [[maybe_unused]] Vector3 *v, \
      [[maybe_unused]] Matrix3 *r, [[maybe_unused]] Frame *f, [[maybe_unused]] double *d,          \
      [[maybe_unused]] const std::int32_t *c, [[maybe_unused]] double *o,                          \
      [[maybe_unused]] const std::int32_t *a, [[maybe_unused]] int nc
#define BATON_KERNEL_ARGS in, s, v, r, f, d, c, o, a, nc

/// The kernel of instruction code C (each code has one explicit specialisation below).
template <Code C>
void kernel(BATON_KERNEL_PARAMS) noexcept = delete;

#define BATON_KERNEL(name) \
  template <>              \
  [[gnu::always_inline]] inline void kernel<Code::name>(BATON_KERNEL_PARAMS) noexcept

using CMap = Eigen::Map<const Vector3>;
using MMap = Eigen::Map<Vector3>;

// 3×3 · 3-vector, written out so that it is always inlined.
template <class V>
inline Vector3 mul(const Matrix3& A, const V& x) noexcept {
  return A.col(0) * x[0] + A.col(1) * x[1] + A.col(2) * x[2];
}

// B ← B · Rot(e_i, angle): only two columns change.
inline void rotate_columns(Matrix3& B, int i, double angle) noexcept {
  double s, c;
  detail::sin_cos(angle, s, c);
  const int j = (i + 1) % 3, k = (i + 2) % 3;  // Rot(e_i) maps e_j → c e_j + s e_k
  const Vector3 bj = B.col(j), bk = B.col(k);
  B.col(j) = c * bj + s * bk;
  B.col(k) = c * bk - s * bj;
}

// -------------------------------------------------------------------------------------- scalar

BATON_KERNEL(add) {
  s[in.out] = s[a[0]] + s[a[1]];
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[2 * k]] + d[c[2 * k + 1]];
}

BATON_KERNEL(sub) {
  s[in.out] = s[a[0]] - s[a[1]];
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[2 * k]] - d[c[2 * k + 1]];
}

BATON_KERNEL(mul) {
  const double x = s[a[0]], y = s[a[1]];
  s[in.out] = x * y;
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[2 * k]] * y + x * d[c[2 * k + 1]];
}

BATON_KERNEL(div) {
  const double x = s[a[0]], y = s[a[1]];
  const double q = x / y;
  s[in.out] = q;
  for (int k = 0; k < nc; ++k)
    o[k] = (d[c[2 * k]] - q * d[c[2 * k + 1]]) / y;
}

BATON_KERNEL(atan2) {
  const double y = s[a[0]], x = s[a[1]];
  s[in.out] = std::atan2(y, x);
  const double r2 = x * x + y * y;
  const double gy = r2 > 0.0 ? x / r2 : 0.0, gx = r2 > 0.0 ? -y / r2 : 0.0;
  for (int k = 0; k < nc; ++k)
    o[k] = gy * d[c[2 * k]] + gx * d[c[2 * k + 1]];
}

template <Code K>
[[gnu::always_inline]] inline void min_or_max(BATON_KERNEL_PARAMS) noexcept {
  const double x = s[a[0]], y = s[a[1]];
  const bool first = K == Code::min ? !(y < x) : !(y > x);
  s[in.out] = first ? x : y;
  const int j = first ? 0 : 1;
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[2 * k + j]];
}

BATON_KERNEL(min) {
  min_or_max<Code::min>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(max) {
  min_or_max<Code::max>(BATON_KERNEL_ARGS);
}

template <Code K>
[[gnu::always_inline]] inline void unary_scalar(BATON_KERNEL_PARAMS) noexcept {
  const double x = s[a[0]];
  double val, g;
  switch (K) {
    case Code::neg:
      val = -x, g = -1.0;
      break;
    case Code::sin:
      val = std::sin(x), g = std::cos(x);
      break;
    case Code::cos:
      val = std::cos(x), g = -std::sin(x);
      break;
    case Code::tan:
      val = std::tan(x), g = 1.0 + val * val;
      break;
    case Code::asin:
    case Code::acos: {
      const double xc = std::clamp(x, -1.0, 1.0);
      const double e = 1.0 - x * x;
      g = e > 0.0 ? 1.0 / std::sqrt(e) : 0.0;
      if (K == Code::asin) {
        val = std::asin(xc);
      } else {
        val = std::acos(xc), g = -g;
      }
      break;
    }
    case Code::exp:
      val = std::exp(x), g = val;
      break;
    case Code::log:
      val = std::log(std::max(x, DBL_MIN));
      g = x >= DBL_MIN ? 1.0 / x : 0.0;
      break;
    case Code::sqrt:
      val = x > 0.0 ? std::sqrt(x) : 0.0;
      g = x > 0.0 ? 0.5 / val : 0.0;
      break;
    case Code::abs:
      val = std::abs(x), g = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
      break;
    default:
      val = x * x, g = 2.0 * x;
      break;  // square
  }
  s[in.out] = val;
  for (int k = 0; k < nc; ++k)
    o[k] = g * d[c[k]];
}

BATON_KERNEL(neg) {
  unary_scalar<Code::neg>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(sin) {
  unary_scalar<Code::sin>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(cos) {
  unary_scalar<Code::cos>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(tan) {
  unary_scalar<Code::tan>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(asin) {
  unary_scalar<Code::asin>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(acos) {
  unary_scalar<Code::acos>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(exp) {
  unary_scalar<Code::exp>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(log) {
  unary_scalar<Code::log>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(sqrt) {
  unary_scalar<Code::sqrt>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(abs) {
  unary_scalar<Code::abs>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(square) {
  unary_scalar<Code::square>(BATON_KERNEL_ARGS);
}

BATON_KERNEL(clamp) {
  const double x = s[a[0]], lo = s[a[1]], hi = s[a[2]];
  const int j = x < lo ? 1 : (x > hi ? 2 : 0);
  s[in.out] = s[a[j]];
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[3 * k + j]];
}

BATON_KERNEL(conditional) {
  const int j = s[a[0]] >= 0.0 ? 1 : 2;
  s[in.out] = s[a[j]];
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[3 * k + j]];
}

BATON_KERNEL(smooth_conditional) {
  const double w = s[in.aux[0]];
  const double x = s[a[0]], ya = s[a[1]], yb = s[a[2]];
  const double tau = std::clamp(x / w + 0.5, 0.0, 1.0);
  const double wt = tau * tau * (3.0 - 2.0 * tau);
  const double dw = (tau > 0.0 && tau < 1.0) ? 6.0 * tau * (1.0 - tau) / w : 0.0;
  s[in.out] = wt * ya + (1.0 - wt) * yb;
  const double gc = dw * (ya - yb);
  for (int k = 0; k < nc; ++k) {
    o[k] = gc * d[c[3 * k]] + wt * d[c[3 * k + 1]] + (1.0 - wt) * d[c[3 * k + 2]];
  }
}

BATON_KERNEL(min_jerk) {
  const double t = s[a[0]], t0 = s[a[1]], dur = s[a[2]];
  double val = 0.0, gt = 0.0, gd = 0.0;
  if (!(dur > 0.0)) {
    val = t >= t0 ? 1.0 : 0.0;
  } else {
    const double tau = (t - t0) / dur;
    if (tau >= 1.0) {
      val = 1.0;
    } else if (tau > 0.0) {
      const double t2 = tau * tau;
      val = t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
      const double ds = 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
      gt = ds / dur;         // ∂s/∂t = −∂s/∂t0
      gd = -ds * tau / dur;  // ∂s/∂duration
    }
  }
  s[in.out] = val;
  for (int k = 0; k < nc; ++k) {
    o[k] = gt * (d[c[3 * k]] - d[c[3 * k + 1]]) + gd * d[c[3 * k + 2]];
  }
}

BATON_KERNEL(sum) {
  const int m = in.nops;
  double total = 0.0;
  for (int j = 0; j < m; ++j)
    total += s[a[j]];
  s[in.out] = total;
  for (int k = 0; k < nc; ++k) {
    double g = 0.0;
    for (int j = 0; j < m; ++j)
      g += d[c[m * k + j]];
    o[k] = g;
  }
}

// Distances: d = |c_p − c_q| between the closest points, whose parameters are held fixed in the
// derivative (exact where they are unique: the envelope theorem, ∂d/∂(s, t) = 0 inside, and a
// clamped parameter does not move), with n = (c_p − c_q)/d: ∂d = n · (∂c_p − ∂c_q). At d = 0 the
// derivative is 0 (as norm's). Behaviour on the non-smooth set: docs/expr.md.
BATON_KERNEL(point_segment_distance) {
  const Vector3 p = v[a[0]], s0 = v[a[1]], s1 = v[a[2]];
  const double t = closest_on_segment(s0, s1, p);
  const Vector3 diff = p - (s0 + t * (s1 - s0));
  const double dist = diff.norm();
  s[in.out] = dist;
  const Vector3 n = dist > 0.0 ? Vector3(diff / dist) : Vector3(Vector3::Zero());
  const Vector3 n0 = (1.0 - t) * n, n1 = t * n;
  for (int k = 0; k < nc; ++k) {
    o[k] =
        n.dot(CMap(d + c[3 * k])) - n0.dot(CMap(d + c[3 * k + 1])) - n1.dot(CMap(d + c[3 * k + 2]));
  }
}

BATON_KERNEL(segment_distance) {
  const Vector3 p0 = v[a[0]], p1 = v[a[1]], q0 = v[a[2]], q1 = v[a[3]];
  const SegmentClosest cl = closest_segments(p0, p1, q0, q1);
  const Vector3 diff = (p0 + cl.s * (p1 - p0)) - (q0 + cl.t * (q1 - q0));
  const double dist = diff.norm();
  s[in.out] = dist;
  const Vector3 n = dist > 0.0 ? Vector3(diff / dist) : Vector3(Vector3::Zero());
  const Vector3 np0 = (1.0 - cl.s) * n, np1 = cl.s * n, nq0 = (1.0 - cl.t) * n, nq1 = cl.t * n;
  for (int k = 0; k < nc; ++k) {
    o[k] = np0.dot(CMap(d + c[4 * k])) + np1.dot(CMap(d + c[4 * k + 1])) -
           nq0.dot(CMap(d + c[4 * k + 2])) - nq1.dot(CMap(d + c[4 * k + 3]));
  }
}

BATON_KERNEL(dot) {
  const Vector3& x = v[a[0]];
  const Vector3& y = v[a[1]];
  s[in.out] = x.dot(y);
  for (int k = 0; k < nc; ++k)
    o[k] = CMap(d + c[2 * k]).dot(y) + x.dot(CMap(d + c[2 * k + 1]));
}

BATON_KERNEL(norm) {
  const Vector3& x = v[a[0]];
  const double nn = x.norm();
  s[in.out] = nn;
  const Vector3 g = nn > 0.0 ? Vector3(x / nn) : Vector3(Vector3::Zero());
  for (int k = 0; k < nc; ++k)
    o[k] = g.dot(CMap(d + c[k]));
}

BATON_KERNEL(coord) {
  const int i = in.aux[0];
  s[in.out] = v[a[0]][i];
  for (int k = 0; k < nc; ++k)
    o[k] = d[c[k] + i];
}

// -------------------------------------------------------------------------------------- vector

BATON_KERNEL(vadd) {
  v[in.out] = v[a[0]] + v[a[1]];
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = CMap(d + c[2 * k]) + CMap(d + c[2 * k + 1]);
}

BATON_KERNEL(vsub) {
  v[in.out] = v[a[0]] - v[a[1]];
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = CMap(d + c[2 * k]) - CMap(d + c[2 * k + 1]);
}

BATON_KERNEL(vneg) {
  v[in.out] = -v[a[0]];
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = -CMap(d + c[k]);
}

BATON_KERNEL(smulv) {
  const double x = s[a[0]];
  const Vector3 y = v[a[1]];
  v[in.out] = x * y;
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = d[c[2 * k]] * y + x * CMap(d + c[2 * k + 1]);
  }
}

BATON_KERNEL(vdivs) {
  const double y = s[a[1]];
  const Vector3 u = v[a[0]] / y;
  v[in.out] = u;
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = (CMap(d + c[2 * k]) - d[c[2 * k + 1]] * u) / y;
  }
}

BATON_KERNEL(cross) {
  const Vector3 x = v[a[0]], y = v[a[1]];
  v[in.out] = x.cross(y);
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = CMap(d + c[2 * k]).cross(y) + x.cross(CMap(d + c[2 * k + 1]));
  }
}

BATON_KERNEL(normalized) {
  const Vector3 x = v[a[0]];
  const double nn = x.norm();
  if (nn > 0.0) {
    const Vector3 u = x / nn;
    v[in.out] = u;
    for (int k = 0; k < nc; ++k) {
      const CMap dx(d + c[k]);
      MMap(o + 3 * k) = (dx - u * u.dot(dx)) / nn;
    }
  } else {
    v[in.out].setZero();
    for (int k = 0; k < 3 * nc; ++k)
      o[k] = 0.0;
  }
}

BATON_KERNEL(make_vector) {
  v[in.out] = Vector3(s[a[0]], s[a[1]], s[a[2]]);
  for (int k = 0; k < nc; ++k) {
    o[3 * k] = d[c[3 * k]];
    o[3 * k + 1] = d[c[3 * k + 1]];
    o[3 * k + 2] = d[c[3 * k + 2]];
  }
}

BATON_KERNEL(lerp) {
  const Vector3 x = v[a[0]], y = v[a[1]];
  const double t = s[a[2]];
  const Vector3 diff = y - x;
  v[in.out] = x + t * diff;
  for (int k = 0; k < nc; ++k) {
    const CMap dx(d + c[3 * k]), dy(d + c[3 * k + 1]);
    MMap(o + 3 * k) = (1.0 - t) * dx + t * dy + d[c[3 * k + 2]] * diff;
  }
}

BATON_KERNEL(rot_mul_vec) {
  const Matrix3 R = r[a[0]];
  const Vector3 w = mul(R, v[a[1]]);
  v[in.out] = w;
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = CMap(d + c[2 * k]).cross(w) + mul(R, CMap(d + c[2 * k + 1]));
  }
}

BATON_KERNEL(rot_col) {
  const Vector3 col = r[a[0]].col(in.aux[0]);
  v[in.out] = col;
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = CMap(d + c[k]).cross(col);
}

BATON_KERNEL(rot_log) {
  if (nc == 0) {
    v[in.out] = detail::so3_log(r[a[0]]);
    return;
  }
  Matrix3 J;
  v[in.out] = detail::so3_log(r[a[0]], &J);
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = mul(J, CMap(d + c[k]));
}

BATON_KERNEL(origin) {
  v[in.out] = f[a[0]].p;
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = CMap(d + c[k]);
}

BATON_KERNEL(frame_mul_point) {
  const Frame& F = f[a[0]];
  const Vector3 w = mul(F.R, v[a[1]]);
  v[in.out] = w + F.p;
  for (int k = 0; k < nc; ++k) {
    const double* df = d + c[2 * k];
    MMap(o + 3 * k) = CMap(df) + CMap(df + 3).cross(w) + mul(F.R, CMap(d + c[2 * k + 1]));
  }
}

// ------------------------------------------------------------------------------------ rotation

BATON_KERNEL(rot_mul) {
  const Matrix3 A = r[a[0]];
  r[in.out].noalias() = A.lazyProduct(r[a[1]]);
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = CMap(d + c[2 * k]) + mul(A, CMap(d + c[2 * k + 1]));
  }
}

BATON_KERNEL(rot_inv) {
  const Matrix3 Rt = r[a[0]].transpose();
  r[in.out] = Rt;
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = -mul(Rt, CMap(d + c[k]));
}

BATON_KERNEL(rot_axis_const) {
  const Vector3 axis = v[in.aux[0]];
  r[in.out] = detail::axis_angle(axis, s[a[0]]);
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = d[c[k]] * axis;
}

BATON_KERNEL(rot_exp) {
  const Vector3 phi = v[a[0]];
  if (nc == 0) {
    r[in.out] = detail::so3_exp(phi);
    return;
  }
  Matrix3 J;
  detail::so3_exp_and_left_jacobian(phi, r[in.out], J);
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = mul(J, CMap(d + c[k]));
}

BATON_KERNEL(rotation_of) {
  r[in.out] = f[a[0]].R;
  for (int k = 0; k < nc; ++k)
    MMap(o + 3 * k) = CMap(d + c[k] + 3);
}

// --------------------------------------------------------------------------------------- frame

BATON_KERNEL(frame_mul) {
  const Frame A = f[a[0]];
  const Frame& B = f[a[1]];
  const Vector3 w = mul(A.R, B.p);
  Frame& out = f[in.out];
  out.R.noalias() = A.R.lazyProduct(B.R);
  out.p = w + A.p;
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[2 * k];
    const double* db = d + c[2 * k + 1];
    MMap(o + 6 * k) = CMap(da) + CMap(da + 3).cross(w) + mul(A.R, CMap(db));
    MMap(o + 6 * k + 3) = CMap(da + 3) + mul(A.R, CMap(db + 3));
  }
}

BATON_KERNEL(frame_inv) {
  const Frame A = f[a[0]];
  const Matrix3 Rt = A.R.transpose();
  f[in.out].R = Rt;
  f[in.out].p = -mul(Rt, A.p);
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[k];
    const CMap w(da + 3);
    MMap(o + 6 * k) = mul(Rt, Vector3(w.cross(A.p) - CMap(da)));
    MMap(o + 6 * k + 3) = -mul(Rt, w);
  }
}

BATON_KERNEL(frame_rp) {
  f[in.out].R = r[a[0]];
  f[in.out].p = v[a[1]];
  for (int k = 0; k < nc; ++k) {
    MMap(o + 6 * k) = CMap(d + c[2 * k + 1]);
    MMap(o + 6 * k + 3) = CMap(d + c[2 * k]);
  }
}

BATON_KERNEL(frame_r) {
  f[in.out].R = r[a[0]];
  f[in.out].p.setZero();
  for (int k = 0; k < nc; ++k) {
    MMap(o + 6 * k).setZero();
    MMap(o + 6 * k + 3) = CMap(d + c[k]);
  }
}

BATON_KERNEL(frame_p) {
  f[in.out].R.setIdentity();
  f[in.out].p = v[a[0]];
  for (int k = 0; k < nc; ++k) {
    MMap(o + 6 * k) = CMap(d + c[k]);
    MMap(o + 6 * k + 3).setZero();
  }
}

// -------------------------------------------------------------- fused frame and rotation forms

BATON_KERNEL(frame_mul_const_r) {
  const Frame& A = f[a[0]];
  const Frame& C = f[in.aux[0]];
  const Vector3 w = mul(A.R, C.p);
  Frame& out = f[in.out];
  out.p = w + A.p;
  out.R.noalias() = A.R.lazyProduct(C.R);
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[k];
    MMap(o + 6 * k) = CMap(da) + CMap(da + 3).cross(w);
    MMap(o + 6 * k + 3) = CMap(da + 3);
  }
}

BATON_KERNEL(frame_mul_const_l) {
  const Frame& C = f[in.aux[0]];
  const Frame& B = f[a[0]];
  Frame& out = f[in.out];
  out.p = mul(C.R, B.p) + C.p;
  out.R.noalias() = C.R.lazyProduct(B.R);
  for (int k = 0; k < nc; ++k) {
    const double* db = d + c[k];
    MMap(o + 6 * k) = mul(C.R, CMap(db));
    MMap(o + 6 * k + 3) = mul(C.R, CMap(db + 3));
  }
}

template <Code K>
[[gnu::always_inline]] inline void frame_mul_rot_joint_kernel(BATON_KERNEL_PARAMS) noexcept {
  const Frame& A = f[a[0]];
  constexpr bool fused = K == Code::frame_mul_const_rot_joint;
  const Vector3& axis = v[in.aux[fused ? 1 : 0]];
  Frame& out = f[in.out];
  Vector3 w = Vector3::Zero();
  if (fused) {
    const Frame& C = f[in.aux[0]];
    w = mul(A.R, C.p);
    out.p = w + A.p;
    out.R.noalias() = A.R.lazyProduct(C.R);
  } else {
    out.p = A.p;
    out.R = A.R;
  }
  Vector3 z;  // the joint axis in the reference frame
  if (in.axis >= 0) {
    rotate_columns(out.R, in.axis, s[a[1]]);
    z = out.R.col(in.axis);
  } else {
    const Matrix3 B = out.R;
    out.R.noalias() = B.lazyProduct(detail::axis_angle(axis, s[a[1]]));
    z = mul(out.R, axis);
  }
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[2 * k];
    const CMap wa(da + 3);
    MMap(o + 6 * k) = CMap(da) + wa.cross(w);
    MMap(o + 6 * k + 3) = wa + d[c[2 * k + 1]] * z;
  }
}

BATON_KERNEL(frame_mul_rot_joint) {
  frame_mul_rot_joint_kernel<Code::frame_mul_rot_joint>(BATON_KERNEL_ARGS);
}
BATON_KERNEL(frame_mul_const_rot_joint) {
  frame_mul_rot_joint_kernel<Code::frame_mul_const_rot_joint>(BATON_KERNEL_ARGS);
}

BATON_KERNEL(frame_mul_trans_joint) {
  const Frame& A = f[a[0]];
  const double dq = s[a[1]];
  const Vector3 u = mul(A.R, v[in.aux[0]]);
  const Vector3 w = dq * u;
  Frame& out = f[in.out];
  out.R = A.R;
  out.p = A.p + w;
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[2 * k];
    const CMap wa(da + 3);
    MMap(o + 6 * k) = CMap(da) + wa.cross(w) + d[c[2 * k + 1]] * u;
    MMap(o + 6 * k + 3) = wa;
  }
}

BATON_KERNEL(frame_mul_inv_l) {
  const Frame& A = f[a[0]];
  const Frame& B = f[a[1]];
  const Matrix3 At = A.R.transpose();
  const Vector3 dp = B.p - A.p;
  Frame& out = f[in.out];
  out.R.noalias() = At.lazyProduct(B.R);
  out.p = mul(At, dp);
  for (int k = 0; k < nc; ++k) {
    const double* da = d + c[2 * k];
    const double* db = d + c[2 * k + 1];
    const CMap wa(da + 3);
    MMap(o + 6 * k) = mul(At, Vector3(CMap(db) - CMap(da) - wa.cross(dp)));
    MMap(o + 6 * k + 3) = mul(At, Vector3(CMap(db + 3) - wa));
  }
}

BATON_KERNEL(rot_mul_inv_l) {
  const Matrix3 At = r[a[0]].transpose();
  r[in.out].noalias() = At.lazyProduct(r[a[1]]);
  for (int k = 0; k < nc; ++k) {
    MMap(o + 3 * k) = mul(At, Vector3(CMap(d + c[2 * k + 1]) - CMap(d + c[2 * k])));
  }
}

BATON_KERNEL(rot_inv_mul_vec) {
  const Matrix3 At = r[a[0]].transpose();
  const Vector3 x = v[a[1]];
  v[in.out] = mul(At, x);
  for (int k = 0; k < nc; ++k) {
    const CMap wa(d + c[2 * k]);
    MMap(o + 3 * k) = mul(At, Vector3(CMap(d + c[2 * k + 1]) - wa.cross(x)));
  }
}

// ---------------------------------------------------------------------------------- dispatch

/// Operand value indices: inline, or in the operand pool for the table's n-ary ops.
template <Code C>
[[gnu::always_inline]] inline const std::int32_t* operands(const Instruction& in,
                                                           const Pools& p) noexcept {
  if constexpr (code(C) < code(Op::constant)) {
    if constexpr (op_info(static_cast<Op>(code(C))).arity == kAnyArity) {
      return p.operands + in.arg[0];
    }
  }
  return in.arg;
}

/// One instruction: its value and its first nc derivative columns (in.ncols, or 0 for values only).
[[gnu::always_inline]] inline void execute(const Instruction& in, const Pools& p, int nc) noexcept {
  const std::int32_t* c = p.cmap + in.cmap;
  double* o = p.d + in.dout;
  switch (static_cast<Code>(in.op)) {
#define BATON_EXPR_DISPATCH(name, ...)                                                      \
  case Code::name:                                                                          \
    kernel<Code::name>(in, p.s, p.v, p.r, p.f, p.d, c, o, operands<Code::name>(in, p), nc); \
    return;
    BATON_EXPR_OPS(BATON_EXPR_DISPATCH)
    BATON_EXPR_FUSED(BATON_EXPR_DISPATCH)
#undef BATON_EXPR_DISPATCH
  }
}

}  // namespace baton::expr::detail
