// The extension module baton._baton: one submodule per layer, named as the C++ namespaces
// (baton.expr, baton.model, baton.task, baton.qp, baton.control, baton.handover, baton.sim), and
// baton.Error carrying baton::Error's message.

#include <Eigen/LU>
#include <cmath>
#include <sstream>

#include "baton/error.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i)
    s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

std::string expected_text(Eigen::Index rows, Eigen::Index cols) {
  const auto dim = [](Eigen::Index d) { return d < 0 ? std::string("n") : std::to_string(d); };
  return cols == 0 ? "(" + dim(rows) + ",)" : "(" + dim(rows) + ", " + dim(cols) + ")";
}

}  // namespace

DoubleArray as_array(const py::handle& value, const char* name, Eigen::Index rows,
                     Eigen::Index cols) {
  const std::string what = name;
  if (value.is_none() || py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value))
    throw py::type_error(what + ": expected an array of numbers, got " +
                         std::string(py::str(py::type::handle_of(value).attr("__name__"))));
  if (py::isinstance<py::array>(value)) {
    const char kind = py::reinterpret_borrow<py::array>(value).dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
      throw py::type_error(what + ": expected an array of real numbers, got dtype " +
                           std::string(py::str(py::reinterpret_borrow<py::array>(value).dtype())));
  }
  DoubleArray a = DoubleArray::ensure(value);
  if (!a)
    throw py::type_error(what + ": expected an array of numbers, got " +
                         std::string(py::repr(value)));
  const bool ok = cols == 0 ? a.ndim() == 1 && (rows < 0 || a.shape(0) == rows)
                            : a.ndim() == 2 && (rows < 0 || a.shape(0) == rows) &&
                                  (cols < 0 || a.shape(1) == cols);
  if (!ok)
    throw py::value_error(what + ": expected shape " + expected_text(rows, cols) + ", got " +
                          shape_text(a));
  return a;
}

Eigen::VectorXd to_vector(const py::handle& value, const char* name, Eigen::Index n) {
  DoubleArray keep;
  return as_vector(value, name, n, keep);
}

expr::Vector3 to_vector3(const py::handle& value, const char* name) {
  DoubleArray keep;
  return as_vector(value, name, 3, keep);
}

expr::Matrix3 to_matrix3(const py::handle& value, const char* name) {
  const DoubleArray a = as_array(value, name, 3, 3);
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
}

expr::Matrix3 to_rotation(const py::handle& value, const char* name) {
  const expr::Matrix3 R = to_matrix3(value, name);
  if (!R.allFinite() || (R.transpose() * R - expr::Matrix3::Identity()).norm() > 1e-6 ||
      R.determinant() < 0.0)
    throw py::value_error(std::string(name) +
                          ": expected a rotation matrix (orthonormal, det +1, to 1e-6)");
  return R;
}

std::vector<double> to_matrix(const py::handle& value, const char* name, Eigen::Index rows,
                              Eigen::Index cols, Eigen::Index* out_rows, Eigen::Index* out_cols) {
  const DoubleArray a = as_array(value, name, rows, cols);
  *out_rows = a.shape(0);
  *out_cols = a.shape(1);
  return {a.data(), a.data() + a.size()};
}

py::array_t<double> copy_array(const double* data, std::size_t n) {
  py::array_t<double> out(static_cast<py::ssize_t>(n));
  std::copy(data, data + n, out.mutable_data());
  return out;
}

}  // namespace baton::python

PYBIND11_MODULE(_baton, m) {
  namespace py = pybind11;
  using namespace baton::python;
  m.doc() = "baton: constraint-based robot control and human-robot object handovers";
  // baton.Error: what() is "baton: " + the message naming the file, key or constraint at fault.
  py::register_exception<baton::Error>(m, "Error", PyExc_RuntimeError);

  py::module_ expr = m.def_submodule("expr", "Expression graphs and compiled plans");
  py::module_ model = m.def_submodule("model", "Robot models from URDF");
  py::module_ task = m.def_submodule("task", "Task specifications");
  py::module_ qp = m.def_submodule("qp", "baton's dense QP solver");
  py::module_ control = m.def_submodule("control", "The constraint-based controller");
  py::module_ handover = m.def_submodule("handover", "The handover skill");
  py::module_ sim = m.def_submodule("sim", "Simulated trials and campaigns");
  bind_expr(expr);
  bind_model(model);
  bind_task(task);
  bind_qp(qp);
  bind_control(control);
  bind_handover(handover);
  bind_sim(sim);
}
