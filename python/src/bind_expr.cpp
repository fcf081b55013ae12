// baton.expr: value types (Frame), expressions with operators and functions, compiled plans.

#include "baton/expr/expr.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using expr::FrameExpr;
using expr::RotationExpr;
using expr::ScalarExpr;
using expr::VectorExpr;

/// A constant of the type the value has: a number, a 3-vector, a 3×3 rotation or a Frame.
py::object constant_of(const py::object& value) {
  if (py::isinstance<expr::Frame>(value))
    return py::cast(expr::constant(value.cast<expr::Frame>()));
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))
    return py::cast(expr::constant(value.cast<double>()));
  const py::array a = py::array::ensure(value);
  if (a && a.ndim() == 1) return py::cast(expr::constant(to_vector3(value, "value")));
  if (a && a.ndim() == 2) return py::cast(expr::constant_rotation(to_matrix3(value, "value")));
  throw py::type_error("value: expected a number, a 3-vector, a 3×3 rotation matrix or a Frame");
}

void set_plan_input(expr::Plan& plan, std::string_view name, const py::object& value) {
  for (const auto& in : plan.inputs()) {
    if (in.name != name) continue;
    switch (in.type) {
      case 0:
        plan.set_input(expr::Input<double>{in.value}, value.cast<double>());
        return;
      case 1:
        plan.set_input(expr::Input<expr::Vector3>{in.value}, to_vector3(value, "value"));
        return;
      case 2:
        plan.set_input(expr::Input<expr::Matrix3>{in.value}, to_rotation(value, "value"));
        return;
      default:
        plan.set_input(expr::Input<expr::Frame>{in.value}, value.cast<expr::Frame>());
        return;
    }
  }
  throw py::key_error("the plan has no input '" + std::string(name) + "'");
}

}  // namespace

void bind_expr(py::module_& m) {
  py::class_<expr::Frame>(m, "Frame",
                          "A rigid transform: x_ref = R x_local + p (R 3×3 rotation, p [m]).")
      .def(py::init<>())
      .def(py::init([](const py::object& R, const py::object& p) {
             return expr::Frame{to_rotation(R, "R"), to_vector3(p, "p")};
           }),
           py::arg("R"), py::arg("p"))
      .def_property(
          "R", [](const expr::Frame& f) { return expr::Matrix3(f.R); },
          [](expr::Frame& f, const py::object& R) { f.R = to_rotation(R, "R"); })
      .def_property(
          "p", [](const expr::Frame& f) { return expr::Vector3(f.p); },
          [](expr::Frame& f, const py::object& p) { f.p = to_vector3(p, "p"); })
      .def(
          "matrix",
          [](const expr::Frame& f) {
            Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
            T.topLeftCorner<3, 3>() = f.R;
            T.topRightCorner<3, 1>() = f.p;
            return T;
          },
          "The 4×4 homogeneous matrix.")
      .def("__repr__", [](const expr::Frame& f) {
        return "Frame(p=" + std::string(py::repr(py::cast(expr::Vector3(f.p)))) + ")";
      });

  py::enum_<expr::VariableKind>(m, "VariableKind")
      .value("joint", expr::VariableKind::joint)
      .value("feature", expr::VariableKind::feature)
      .value("time", expr::VariableKind::time);

  auto scalar = py::class_<ScalarExpr>(m, "ScalarExpr", "A scalar-valued expression.");
  auto vector = py::class_<VectorExpr>(m, "VectorExpr", "A 3-vector-valued expression.");
  auto rotation = py::class_<RotationExpr>(m, "RotationExpr", "A rotation-valued expression.");
  auto frame = py::class_<FrameExpr>(m, "FrameExpr", "A frame-valued expression.");

  scalar.def(py::init<>())
      .def(py::init<double>(), py::arg("value"))
      .def(
          "__add__", [](const ScalarExpr& a, const ScalarExpr& b) { return a + b; },
          py::is_operator())
      .def(
          "__radd__", [](const ScalarExpr& a, double b) { return ScalarExpr(b) + a; },
          py::is_operator())
      .def(
          "__sub__", [](const ScalarExpr& a, const ScalarExpr& b) { return a - b; },
          py::is_operator())
      .def(
          "__rsub__", [](const ScalarExpr& a, double b) { return ScalarExpr(b) - a; },
          py::is_operator())
      .def(
          "__mul__", [](const ScalarExpr& a, const ScalarExpr& b) { return a * b; },
          py::is_operator())
      .def(
          "__mul__", [](const ScalarExpr& a, const VectorExpr& v) { return a * v; },
          py::is_operator())
      .def(
          "__rmul__", [](const ScalarExpr& a, double b) { return ScalarExpr(b) * a; },
          py::is_operator())
      .def(
          "__truediv__", [](const ScalarExpr& a, const ScalarExpr& b) { return a / b; },
          py::is_operator())
      .def(
          "__rtruediv__", [](const ScalarExpr& a, double b) { return ScalarExpr(b) / a; },
          py::is_operator())
      .def("__neg__", [](const ScalarExpr& a) { return -a; })
      .def("__abs__", [](const ScalarExpr& a) { return expr::abs(a); });
  py::implicitly_convertible<py::float_, ScalarExpr>();
  py::implicitly_convertible<py::int_, ScalarExpr>();

  vector.def(py::init<>())
      .def(
          "__add__", [](const VectorExpr& a, const VectorExpr& b) { return a + b; },
          py::is_operator())
      .def(
          "__sub__", [](const VectorExpr& a, const VectorExpr& b) { return a - b; },
          py::is_operator())
      .def("__neg__", [](const VectorExpr& a) { return -a; })
      .def(
          "__mul__", [](const VectorExpr& v, const ScalarExpr& s) { return v * s; },
          py::is_operator())
      .def(
          "__rmul__", [](const VectorExpr& v, const ScalarExpr& s) { return s * v; },
          py::is_operator())
      .def(
          "__truediv__", [](const VectorExpr& v, const ScalarExpr& s) { return v / s; },
          py::is_operator());

  rotation.def(py::init<>())
      .def(
          "__mul__", [](const RotationExpr& a, const RotationExpr& b) { return a * b; },
          py::is_operator())
      .def(
          "__mul__", [](const RotationExpr& R, const VectorExpr& v) { return R * v; },
          py::is_operator());

  frame.def(py::init<>())
      .def(
          "__mul__", [](const FrameExpr& a, const FrameExpr& b) { return a * b; },
          py::is_operator())
      .def(
          "__mul__", [](const FrameExpr& F, const VectorExpr& v) { return F * v; },
          py::is_operator());

  // Leaves.
  m.def("constant", &constant_of, py::arg("value"),
        "A constant: a number, a 3-vector, a 3×3 rotation matrix or a Frame.");
  m.def(
      "constant_rotation",
      [](const py::object& R) { return expr::constant_rotation(to_matrix3(R, "R")); },
      py::arg("R"));
  m.def("variable", &expr::variable, py::arg("name"), py::arg("kind"));
  m.def("input_scalar", &expr::input_scalar, py::arg("name"));
  m.def("input_vector", &expr::input_vector, py::arg("name"));
  m.def("input_rotation", &expr::input_rotation, py::arg("name"));
  m.def("input_frame", &expr::input_frame, py::arg("name"));

  // Scalar functions.
  using S = const ScalarExpr&;
  m.def("sin", [](S a) { return expr::sin(a); });
  m.def("cos", [](S a) { return expr::cos(a); });
  m.def("tan", [](S a) { return expr::tan(a); });
  m.def("asin", [](S a) { return expr::asin(a); });
  m.def("acos", [](S a) { return expr::acos(a); });
  m.def(
      "atan2", [](S y, S x) { return expr::atan2(y, x); }, py::arg("y"), py::arg("x"));
  m.def("exp", [](S a) { return expr::exp(a); });
  m.def("exp", [](const VectorExpr& phi) { return expr::exp(phi); });
  m.def("log", [](S a) { return expr::log(a); });
  m.def("log", [](const RotationExpr& R) { return expr::log(R); });
  m.def("sqrt", [](S a) { return expr::sqrt(a); });
  m.def("abs", [](S a) { return expr::abs(a); });
  m.def("square", [](S a) { return expr::square(a); });
  m.def("min", [](S a, S b) { return expr::min(a, b); });
  m.def("max", [](S a, S b) { return expr::max(a, b); });
  m.def(
      "clamp", [](S x, S lo, S hi) { return expr::clamp(x, lo, hi); }, py::arg("x"), py::arg("lo"),
      py::arg("hi"));
  m.def(
      "conditional", [](S c, S a, S b) { return expr::conditional(c, a, b); }, py::arg("c"),
      py::arg("a"), py::arg("b"));
  m.def(
      "smooth_conditional",
      [](S c, S a, S b, double width) { return expr::smooth_conditional(c, a, b, width); },
      py::arg("c"), py::arg("a"), py::arg("b"), py::arg("width"));
  m.def(
      "min_jerk", [](S t, S t0, S duration) { return expr::min_jerk(t, t0, duration); },
      py::arg("t"), py::arg("t0"), py::arg("duration"));

  // Vector functions.
  using V = const VectorExpr&;
  m.def("dot", [](V a, V b) { return expr::dot(a, b); });
  m.def("cross", [](V a, V b) { return expr::cross(a, b); });
  m.def("norm", [](V v) { return expr::norm(v); });
  m.def("normalized", [](V v) { return expr::normalized(v); });
  m.def(
      "coord", [](V v, int i) { return expr::coord(v, i); }, py::arg("v"), py::arg("i"));
  m.def("x", [](V v) { return expr::x(v); });
  m.def("y", [](V v) { return expr::y(v); });
  m.def("z", [](V v) { return expr::z(v); });
  m.def("vector", [](S sx, S sy, S sz) { return expr::vector(sx, sy, sz); });
  m.def(
      "lerp", [](V a, V b, S s) { return expr::lerp(a, b, s); }, py::arg("a"), py::arg("b"),
      py::arg("s"));

  // Rotation functions.
  using R = const RotationExpr&;
  m.def("inverse", [](R r) { return expr::inverse(r); });
  m.def("inverse", [](const FrameExpr& f) { return expr::inverse(f); });
  m.def("x_axis", [](R r) { return expr::x_axis(r); });
  m.def("y_axis", [](R r) { return expr::y_axis(r); });
  m.def("z_axis", [](R r) { return expr::z_axis(r); });
  m.def("rot_x", [](S a) { return expr::rot_x(a); });
  m.def("rot_y", [](S a) { return expr::rot_y(a); });
  m.def("rot_z", [](S a) { return expr::rot_z(a); });
  m.def(
      "rot_axis",
      [](const py::object& axis, S angle) {
        if (py::isinstance<VectorExpr>(axis)) return expr::rot_axis(axis.cast<VectorExpr>(), angle);
        return expr::rot_axis(to_vector3(axis, "axis"), angle);
      },
      py::arg("axis"), py::arg("angle"));
  m.def(
      "slerp", [](R r0, R r1, S s) { return expr::slerp(r0, r1, s); }, py::arg("R0"), py::arg("R1"),
      py::arg("s"));

  // Frame functions.
  m.def("origin", [](const FrameExpr& f) { return expr::origin(f); });
  m.def("rotation", [](const FrameExpr& f) { return expr::rotation(f); });
  m.def(
      "frame", [](R r, V p) { return expr::frame(r, p); }, py::arg("R"), py::arg("p"));
  m.def(
      "frame", [](R r) { return expr::frame(r); }, py::arg("R"));
  m.def(
      "frame", [](V p) { return expr::frame(p); }, py::arg("p"));
  m.def(
      "translate",
      [](const py::object& axis, S d) { return expr::translate(to_vector3(axis, "axis"), d); },
      py::arg("axis"), py::arg("d"));

  // Plans: compile outputs, evaluate values and Jacobians (rows × variables).
  py::class_<expr::Output<double>>(m, "OutputScalar");
  py::class_<expr::Output<expr::Vector3>>(m, "OutputVector");
  py::class_<expr::Output<expr::Matrix3>>(m, "OutputRotation");
  py::class_<expr::Output<expr::Frame>>(m, "OutputFrame");
  py::class_<expr::Input<double>>(m, "InputScalar");
  py::class_<expr::Input<expr::Vector3>>(m, "InputVector");
  py::class_<expr::Input<expr::Matrix3>>(m, "InputRotation");
  py::class_<expr::Input<expr::Frame>>(m, "InputFrame");

  py::class_<expr::Plan>(m, "Plan", "A compiled set of outputs (PlanBuilder.compile()).")
      .def("num_variables", &expr::Plan::num_variables)
      .def("variable_names",
           [](const expr::Plan& p) {
             return std::vector<std::string>(p.variable_names().begin(), p.variable_names().end());
           })
      .def("column", &expr::Plan::column, py::arg("variable"))
      .def("num_instructions", [](const expr::Plan& p) { return p.num_instructions(); })
      .def("has_input", &expr::Plan::has_input, py::arg("name"))
      .def(
          "set_variables",
          [](expr::Plan& p, const py::object& values) {
            DoubleArray keep;
            p.set_variables(as_vector(values, "values", p.num_variables(), keep));
          },
          py::arg("values"))
      .def(
          "set_variable",
          [](expr::Plan& p, int column, double value) {
            if (column < 0 || column >= p.num_variables())
              throw py::index_error("column " + std::to_string(column) + " out of range");
            p.set_variable(column, value);
          },
          py::arg("column"), py::arg("value"))
      .def("set_input", &set_plan_input, py::arg("name"), py::arg("value"),
           "Writes the input channel `name` (a number, 3-vector, rotation matrix or Frame).")
      .def("evaluate", [](expr::Plan& p) { p.evaluate(); })
      .def("value", [](const expr::Plan& p, expr::Output<double> o) { return p.value(o); })
      .def("value", [](const expr::Plan& p,
                       expr::Output<expr::Vector3> o) { return expr::Vector3(p.value(o)); })
      .def("value", [](const expr::Plan& p,
                       expr::Output<expr::Matrix3> o) { return expr::Matrix3(p.value(o)); })
      .def("value", [](const expr::Plan& p, expr::Output<expr::Frame> o) { return p.value(o); })
      .def("jacobian", [](const expr::Plan& p,
                          expr::Output<double> o) { return Eigen::MatrixXd(p.jacobian(o)); })
      .def("jacobian", [](const expr::Plan& p,
                          expr::Output<expr::Vector3> o) { return Eigen::MatrixXd(p.jacobian(o)); })
      .def("jacobian", [](const expr::Plan& p,
                          expr::Output<expr::Matrix3> o) { return Eigen::MatrixXd(p.jacobian(o)); })
      .def("jacobian", [](const expr::Plan& p, expr::Output<expr::Frame> o) {
        return Eigen::MatrixXd(p.jacobian(o));
      });

  py::class_<expr::PlanBuilder>(m, "PlanBuilder",
                                "Collects the variable columns and outputs, then compiles a Plan.")
      .def(py::init<std::vector<ScalarExpr>>(), py::arg("variables"))
      .def("add", [](expr::PlanBuilder& b, S e) { return b.add(e); })
      .def("add", [](expr::PlanBuilder& b, V e) { return b.add(e); })
      .def("add", [](expr::PlanBuilder& b, R e) { return b.add(e); })
      .def("add", [](expr::PlanBuilder& b, const FrameExpr& e) { return b.add(e); })
      .def("compile", &expr::PlanBuilder::compile);
}

}  // namespace baton::python
