#include "baton/expr/expression.hpp"

#include <Eigen/LU>
#include <cmath>
#include <string>
#include <utility>

#include "baton/error.hpp"
#include "expr/node.hpp"

namespace baton::expr {

using detail::Node;
using detail::NodePtr;
using detail::Op;
using detail::Type;

namespace {

std::shared_ptr<Node> make(Type type, Op op) {
  auto n = std::make_shared<Node>();
  n->type = type;
  n->op = op;
  return n;
}

// A node of a table op; its type comes from the op table, its operand count is checked against it.
template <Op op, class... Args>
std::shared_ptr<Node> make(const Args&... args) {
  static_assert(!detail::is_leaf(op));
  constexpr detail::OpInfo info = detail::op_info(op);
  static_assert(info.arity == detail::kAnyArity || info.arity == sizeof...(Args),
                "the operand count differs from the op table (src/expr/node.hpp)");
  auto n = make(info.type, op);
  n->args = {args...};
  n->nargs = static_cast<int>(sizeof...(Args));
  return n;
}

std::string format(double value) {
  if (std::isnan(value)) return "NaN";
  return std::to_string(value);
}

void check_finite(double value, const char* what) {
  if (!std::isfinite(value))
    throw Error(std::string(what) + ": value " + format(value) + " is not finite");
}

void check_finite(const Eigen::Ref<const Eigen::MatrixXd>& value, const char* what) {
  if (!value.allFinite()) throw Error(std::string(what) + ": an entry is NaN or infinite");
}

void check_rotation(const Matrix3& R, const char* what) {
  check_finite(R, what);
  const double orth = (R.transpose() * R - Matrix3::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-9 || R.determinant() < 0.0) {
    throw Error(std::string(what) + ": matrix is not a rotation (|RᵀR − I|max = " +
                std::to_string(orth) + ", det = " + std::to_string(R.determinant()) + ")");
  }
}

Vector3 unit_axis(const Vector3& axis, const char* what) {
  check_finite(axis, what);
  const double n = axis.norm();
  if (!(n > 1e-12)) throw Error(std::string(what) + ": zero axis");
  return axis / n;
}

template <Op op>
ScalarExpr unary(const ScalarExpr& a) {
  return ScalarExpr(make<op>(a.node()));
}
template <Op op>
ScalarExpr binary(const ScalarExpr& a, const ScalarExpr& b) {
  return ScalarExpr(make<op>(a.node(), b.node()));
}

bool is_constant_leaf(const NodePtr& n) {
  return n->op == Op::constant;
}

}  // namespace

// --- handles ------------------------------------------------------------------------------------

ScalarExpr::ScalarExpr() : ScalarExpr(0.0) {}
ScalarExpr::ScalarExpr(double value) : node_(constant(value).node()) {}
VectorExpr::VectorExpr() : node_(constant(Vector3(Vector3::Zero())).node()) {}
RotationExpr::RotationExpr() : node_(constant_rotation(Matrix3::Identity()).node()) {}
FrameExpr::FrameExpr() : node_(constant(Frame{}).node()) {}

// --- leaves -------------------------------------------------------------------------------------

ScalarExpr constant(double value) {
  check_finite(value, "constant(double)");
  auto n = make(Type::scalar, Op::constant);
  n->s = value;
  return ScalarExpr(NodePtr(std::move(n)));
}

VectorExpr constant(const Vector3& value) {
  check_finite(value, "constant(Vector3)");
  auto n = make(Type::vector, Op::constant);
  n->v = value;
  return VectorExpr(NodePtr(std::move(n)));
}

RotationExpr constant_rotation(const Matrix3& R) {
  check_rotation(R, "constant_rotation");
  auto n = make(Type::rotation, Op::constant);
  n->m = R;
  return RotationExpr(NodePtr(std::move(n)));
}

FrameExpr constant(const Frame& value) {
  check_rotation(value.R, "constant(Frame).R");
  check_finite(value.p, "constant(Frame).p");
  auto n = make(Type::frame, Op::constant);
  n->m = value.R;
  n->v = value.p;
  return FrameExpr(NodePtr(std::move(n)));
}

ScalarExpr variable(std::string name, VariableKind kind) {
  if (name.empty()) throw Error("variable: empty name");
  auto n = make(Type::scalar, Op::variable);
  n->name = std::move(name);
  n->kind = kind;
  return ScalarExpr(NodePtr(std::move(n)));
}

namespace {
std::shared_ptr<Node> input(Type type, std::string name, const char* what) {
  if (name.empty()) throw Error(std::string(what) + ": empty name");
  auto n = make(type, Op::input);
  n->name = std::move(name);
  return n;
}
}  // namespace

ScalarExpr input_scalar(std::string name) {
  return ScalarExpr(input(Type::scalar, std::move(name), "input_scalar"));
}
VectorExpr input_vector(std::string name) {
  return VectorExpr(input(Type::vector, std::move(name), "input_vector"));
}
RotationExpr input_rotation(std::string name) {
  return RotationExpr(input(Type::rotation, std::move(name), "input_rotation"));
}
FrameExpr input_frame(std::string name) {
  return FrameExpr(input(Type::frame, std::move(name), "input_frame"));
}

// --- scalar -------------------------------------------------------------------------------------

ScalarExpr operator+(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::add>(a, b);
}
ScalarExpr operator-(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::sub>(a, b);
}
ScalarExpr operator*(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::mul>(a, b);
}
ScalarExpr operator/(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::div>(a, b);
}
ScalarExpr operator-(const ScalarExpr& a) {
  return unary<Op::neg>(a);
}
ScalarExpr sin(const ScalarExpr& a) {
  return unary<Op::sin>(a);
}
ScalarExpr cos(const ScalarExpr& a) {
  return unary<Op::cos>(a);
}
ScalarExpr tan(const ScalarExpr& a) {
  return unary<Op::tan>(a);
}
ScalarExpr asin(const ScalarExpr& a) {
  return unary<Op::asin>(a);
}
ScalarExpr acos(const ScalarExpr& a) {
  return unary<Op::acos>(a);
}
ScalarExpr atan2(const ScalarExpr& y, const ScalarExpr& x) {
  return binary<Op::atan2>(y, x);
}
ScalarExpr exp(const ScalarExpr& a) {
  return unary<Op::exp>(a);
}
ScalarExpr log(const ScalarExpr& a) {
  return unary<Op::log>(a);
}
ScalarExpr sqrt(const ScalarExpr& a) {
  return unary<Op::sqrt>(a);
}
ScalarExpr abs(const ScalarExpr& a) {
  return unary<Op::abs>(a);
}
ScalarExpr square(const ScalarExpr& a) {
  return unary<Op::square>(a);
}
ScalarExpr min(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::min>(a, b);
}
ScalarExpr max(const ScalarExpr& a, const ScalarExpr& b) {
  return binary<Op::max>(a, b);
}

ScalarExpr clamp(const ScalarExpr& x, const ScalarExpr& lo, const ScalarExpr& hi) {
  return ScalarExpr(make<Op::clamp>(x.node(), lo.node(), hi.node()));
}

ScalarExpr conditional(const ScalarExpr& c, const ScalarExpr& a, const ScalarExpr& b) {
  return ScalarExpr(make<Op::conditional>(c.node(), a.node(), b.node()));
}

ScalarExpr smooth_conditional(const ScalarExpr& c, const ScalarExpr& a, const ScalarExpr& b,
                              double width) {
  if (!(std::isfinite(width) && width > 0.0)) {
    throw Error("smooth_conditional: width " + format(width) + " must be positive and finite");
  }
  auto n = make<Op::smooth_conditional>(c.node(), a.node(), b.node());
  n->s = width;
  return ScalarExpr(NodePtr(std::move(n)));
}

ScalarExpr min_jerk(const ScalarExpr& t, const ScalarExpr& t0, const ScalarExpr& duration) {
  return ScalarExpr(make<Op::min_jerk>(t.node(), t0.node(), duration.node()));
}

ScalarExpr sum(std::span<const ScalarExpr> terms) {
  if (terms.empty()) return constant(0.0);
  auto n = make(detail::op_info(Op::sum).type, Op::sum);
  for (const ScalarExpr& t : terms)
    n->args.push_back(t.node());
  n->nargs = static_cast<int>(n->args.size());
  return ScalarExpr(NodePtr(std::move(n)));
}

// --- distances ----------------------------------------------------------------------------------

ScalarExpr point_segment_distance(const VectorExpr& p, const VectorExpr& a, const VectorExpr& b) {
  return ScalarExpr(make<Op::point_segment_distance>(p.node(), a.node(), b.node()));
}

ScalarExpr segment_distance(const VectorExpr& p0, const VectorExpr& p1, const VectorExpr& q0,
                            const VectorExpr& q1) {
  return ScalarExpr(make<Op::segment_distance>(p0.node(), p1.node(), q0.node(), q1.node()));
}

// --- vector -------------------------------------------------------------------------------------

VectorExpr operator+(const VectorExpr& a, const VectorExpr& b) {
  return VectorExpr(make<Op::vadd>(a.node(), b.node()));
}
VectorExpr operator-(const VectorExpr& a, const VectorExpr& b) {
  return VectorExpr(make<Op::vsub>(a.node(), b.node()));
}
VectorExpr operator-(const VectorExpr& a) {
  return VectorExpr(make<Op::vneg>(a.node()));
}
VectorExpr operator*(const ScalarExpr& s, const VectorExpr& v) {
  return VectorExpr(make<Op::smulv>(s.node(), v.node()));
}
VectorExpr operator*(const VectorExpr& v, const ScalarExpr& s) {
  return s * v;
}
VectorExpr operator/(const VectorExpr& v, const ScalarExpr& s) {
  return VectorExpr(make<Op::vdivs>(v.node(), s.node()));
}
ScalarExpr dot(const VectorExpr& a, const VectorExpr& b) {
  return ScalarExpr(make<Op::dot>(a.node(), b.node()));
}
VectorExpr cross(const VectorExpr& a, const VectorExpr& b) {
  return VectorExpr(make<Op::cross>(a.node(), b.node()));
}
ScalarExpr norm(const VectorExpr& v) {
  return ScalarExpr(make<Op::norm>(v.node()));
}
VectorExpr normalized(const VectorExpr& v) {
  return VectorExpr(make<Op::normalized>(v.node()));
}
ScalarExpr coord(const VectorExpr& v, int i) {
  if (i < 0 || i > 2) throw Error("coord: index " + std::to_string(i) + " is not 0, 1 or 2");
  auto n = make<Op::coord>(v.node());
  n->index = i;
  return ScalarExpr(NodePtr(std::move(n)));
}
ScalarExpr x(const VectorExpr& v) {
  return coord(v, 0);
}
ScalarExpr y(const VectorExpr& v) {
  return coord(v, 1);
}
ScalarExpr z(const VectorExpr& v) {
  return coord(v, 2);
}
VectorExpr vector(const ScalarExpr& sx, const ScalarExpr& sy, const ScalarExpr& sz) {
  return VectorExpr(make<Op::make_vector>(sx.node(), sy.node(), sz.node()));
}
VectorExpr lerp(const VectorExpr& a, const VectorExpr& b, const ScalarExpr& s) {
  return VectorExpr(make<Op::lerp>(a.node(), b.node(), s.node()));
}

// --- rotation -----------------------------------------------------------------------------------

RotationExpr operator*(const RotationExpr& a, const RotationExpr& b) {
  return RotationExpr(make<Op::rot_mul>(a.node(), b.node()));
}
RotationExpr inverse(const RotationExpr& R) {
  return RotationExpr(make<Op::rot_inv>(R.node()));
}
VectorExpr operator*(const RotationExpr& R, const VectorExpr& v) {
  return VectorExpr(make<Op::rot_mul_vec>(R.node(), v.node()));
}

namespace {
VectorExpr column(const RotationExpr& R, int i) {
  auto n = make<Op::rot_col>(R.node());
  n->index = i;
  return VectorExpr(NodePtr(std::move(n)));
}
RotationExpr rot_unit_axis(const Vector3& unit, const ScalarExpr& angle) {
  auto n = make<Op::rot_axis_const>(angle.node());
  n->v = unit;
  return RotationExpr(NodePtr(std::move(n)));
}
}  // namespace

VectorExpr x_axis(const RotationExpr& R) {
  return column(R, 0);
}
VectorExpr y_axis(const RotationExpr& R) {
  return column(R, 1);
}
VectorExpr z_axis(const RotationExpr& R) {
  return column(R, 2);
}
RotationExpr rot_x(const ScalarExpr& angle) {
  return rot_unit_axis(Vector3::UnitX(), angle);
}
RotationExpr rot_y(const ScalarExpr& angle) {
  return rot_unit_axis(Vector3::UnitY(), angle);
}
RotationExpr rot_z(const ScalarExpr& angle) {
  return rot_unit_axis(Vector3::UnitZ(), angle);
}

RotationExpr rot_axis(const Vector3& axis, const ScalarExpr& angle) {
  return rot_unit_axis(unit_axis(axis, "rot_axis"), angle);
}

RotationExpr rot_axis(const VectorExpr& axis, const ScalarExpr& angle) {
  if (is_constant_leaf(axis.node())) return rot_axis(axis.node()->v, angle);
  return exp(angle * normalized(axis));
}

VectorExpr log(const RotationExpr& R) {
  return VectorExpr(make<Op::rot_log>(R.node()));
}
RotationExpr exp(const VectorExpr& phi) {
  return RotationExpr(make<Op::rot_exp>(phi.node()));
}
RotationExpr slerp(const RotationExpr& R0, const RotationExpr& R1, const ScalarExpr& s) {
  return R0 * exp(s * log(inverse(R0) * R1));
}

// --- frame --------------------------------------------------------------------------------------

FrameExpr operator*(const FrameExpr& a, const FrameExpr& b) {
  return FrameExpr(make<Op::frame_mul>(a.node(), b.node()));
}
FrameExpr inverse(const FrameExpr& F) {
  return FrameExpr(make<Op::frame_inv>(F.node()));
}
VectorExpr operator*(const FrameExpr& F, const VectorExpr& point) {
  return VectorExpr(make<Op::frame_mul_point>(F.node(), point.node()));
}
VectorExpr origin(const FrameExpr& F) {
  return VectorExpr(make<Op::origin>(F.node()));
}
RotationExpr rotation(const FrameExpr& F) {
  return RotationExpr(make<Op::rotation_of>(F.node()));
}
FrameExpr frame(const RotationExpr& R, const VectorExpr& p) {
  return FrameExpr(make<Op::frame_rp>(R.node(), p.node()));
}
FrameExpr frame(const RotationExpr& R) {
  return FrameExpr(make<Op::frame_r>(R.node()));
}
FrameExpr frame(const VectorExpr& p) {
  return FrameExpr(make<Op::frame_p>(p.node()));
}
FrameExpr translate(const Vector3& axis, const ScalarExpr& d) {
  return frame(d * constant(Vector3(unit_axis(axis, "translate"))));
}

}  // namespace baton::expr
