// baton.qp: baton's dense QP solver on numpy data, and the QP instance files.

#include <memory>

#include "baton/qp/instance_file.hpp"
#include "baton/qp/solver.hpp"
#include "common.hpp"

namespace baton::python {

namespace {

using qp::Problem;

/// A solve's result with its vectors cut to the problem's sizes (the solver's are its capacity).
struct SolveResult {
  qp::Result result;
  int n = 0, m = 0, m_general = 0;
};

SolveResult cut(const qp::Result& r, const Problem& p) {
  return {r, p.n, p.m, p.ne + p.ni};
}

py::array_t<double> head(const std::vector<double>& v, int n) {
  return copy_array(v.data(), static_cast<std::size_t>(std::min<std::size_t>(v.size(), n)));
}

std::vector<double> filled(const py::object& value, const char* name, Eigen::Index n, double fill) {
  if (value.is_none()) return std::vector<double>(static_cast<std::size_t>(n), fill);
  const Eigen::VectorXd v = to_vector(value, name, n);
  return {v.data(), v.data() + v.size()};
}

/// A Problem from numpy data: J (m × n), b (m); optional w (m, default 1), wq (n, default 1),
/// mu, lb/ub (n, default none), A ((ne + ni) × n) with lA/uA, the first ne rows equalities.
Problem make_problem(const py::object& J, const py::object& b, const py::object& w,
                     const py::object& wq, double mu, const py::object& lb, const py::object& ub,
                     const py::object& A, const py::object& lA, const py::object& uA, int ne,
                     const py::object& E, const py::object& lE, const py::object& uE,
                     const py::object& wE) {
  Problem p;
  Eigen::Index m = 0, n = 0;
  p.J = to_matrix(J, "J", -1, -1, &m, &n);
  if (n < 1) throw py::value_error("J: expected at least one column (the variables)");
  p.n = static_cast<int>(n);
  p.m = static_cast<int>(m);
  p.b = filled(b, "b", m, 0.0);
  p.w = filled(w, "w", m, 1.0);
  p.wq = filled(wq, "wq", n, 1.0);
  p.mu = mu;
  p.lb = filled(lb, "lb", n, -qp::kInfinity);
  p.ub = filled(ub, "ub", n, qp::kInfinity);
  Eigen::Index rows = 0, cols = 0;
  if (!A.is_none()) p.A = to_matrix(A, "A", -1, n, &rows, &cols);
  if (ne < 0 || ne > rows)
    throw py::value_error("ne: expected 0 ≤ ne ≤ the rows of A (" + std::to_string(rows) +
                          "), got " + std::to_string(ne));
  p.ne = ne;
  p.ni = static_cast<int>(rows) - ne;
  p.lA = filled(lA, "lA", rows, -qp::kInfinity);
  p.uA = filled(uA, "uA", rows, qp::kInfinity);
  Eigen::Index me = 0;
  if (!E.is_none()) p.E = to_matrix(E, "E", -1, n, &me, &cols);
  p.me = static_cast<int>(me);
  p.lE = filled(lE, "lE", me, -qp::kInfinity);
  p.uE = filled(uE, "uE", me, qp::kInfinity);
  p.wE = filled(wE, "wE", me, 1.0);
  return p;
}

}  // namespace

void bind_qp(py::module_& m) {
  m.attr("kInfinity") = qp::kInfinity;
  m.attr("kMaxMagnitude") = qp::kMaxMagnitude;

  py::enum_<qp::SolveStatus>(m, "SolveStatus")
      .value("optimal", qp::SolveStatus::optimal)
      .value("iteration_limit", qp::SolveStatus::iteration_limit)
      .value("infeasible", qp::SolveStatus::infeasible)
      .value("invalid_input", qp::SolveStatus::invalid_input)
      .value("numerical_failure", qp::SolveStatus::numerical_failure);
  py::enum_<qp::Field>(m, "Field")
      .value("none", qp::Field::none)
      .value("dimensions", qp::Field::dimensions)
      .value("J", qp::Field::J)
      .value("b", qp::Field::b)
      .value("w", qp::Field::w)
      .value("wq", qp::Field::wq)
      .value("mu", qp::Field::mu)
      .value("lb", qp::Field::lb)
      .value("ub", qp::Field::ub)
      .value("A", qp::Field::A)
      .value("lA", qp::Field::lA)
      .value("uA", qp::Field::uA);
  py::enum_<qp::FaultReason>(m, "FaultReason")
      .value("none", qp::FaultReason::none)
      .value("not_finite", qp::FaultReason::not_finite)
      .value("negative_weight", qp::FaultReason::negative_weight)
      .value("inverted_bounds", qp::FaultReason::inverted_bounds)
      .value("equality_not_equal", qp::FaultReason::equality_not_equal)
      .value("bad_dimensions", qp::FaultReason::bad_dimensions)
      .value("conflicting_constraint", qp::FaultReason::conflicting_constraint)
      .value("out_of_range", qp::FaultReason::out_of_range)
      .value("overflow", qp::FaultReason::overflow)
      .value("not_factorizable", qp::FaultReason::not_factorizable)
      .value("non_finite_iterate", qp::FaultReason::non_finite_iterate);
  m.def("to_string", [](qp::SolveStatus s) { return std::string(qp::to_string(s)); });
  m.def("to_string", [](qp::FaultReason r) { return std::string(qp::to_string(r)); });
  m.def("to_string", [](qp::Field f) { return std::string(qp::to_string(f)); });
  py::enum_<qp::Activity>(m, "Activity")
      .value("inactive", qp::Activity::inactive)
      .value("lower", qp::Activity::lower)
      .value("upper", qp::Activity::upper)
      .value("equal", qp::Activity::equal);

  py::class_<qp::Fault>(m, "Fault", "The datum or constraint at fault.")
      .def_readonly("field", &qp::Fault::field)
      .def_readonly("reason", &qp::Fault::reason)
      .def_readonly("row", &qp::Fault::row)
      .def_readonly("column", &qp::Fault::column);

  py::class_<qp::Dimensions>(m, "Dimensions")
      .def(py::init([](int n, int m_soft_max, int m_general_max, int m_elastic_max) {
             return qp::Dimensions{n, m_soft_max, m_general_max, m_elastic_max};
           }),
           py::arg("n"), py::arg("m_soft_max") = 0, py::arg("m_general_max") = 0,
           py::arg("m_elastic_max") = 0)
      .def_readwrite("n", &qp::Dimensions::n)
      .def_readwrite("m_soft_max", &qp::Dimensions::m_soft_max)
      .def_readwrite("m_general_max", &qp::Dimensions::m_general_max)
      .def_readwrite("m_elastic_max", &qp::Dimensions::m_elastic_max);

  py::class_<qp::Settings>(m, "Settings")
      .def(py::init<>())
      .def_readwrite("max_iterations", &qp::Settings::max_iterations)
      .def_readwrite("feasibility_tolerance", &qp::Settings::feasibility_tolerance)
      .def_readwrite("dependency_tolerance", &qp::Settings::dependency_tolerance)
      .def_readwrite("regularization", &qp::Settings::regularization)
      .def_readwrite("refinement_passes", &qp::Settings::refinement_passes)
      .def_readwrite("box_fast_path", &qp::Settings::box_fast_path);

  py::class_<Problem>(
      m, "Problem",
      "min ½‖J x − b‖²_W + ½ μ ‖x‖²_Wq  s.t. lb ≤ x ≤ ub, lA ≤ A x ≤ uA "
      "+ ½ Σ wE dist(E x, [lE, uE])² (elastic rows) (the first ne rows of A equalities).")
      .def(py::init(&make_problem), py::arg("J"), py::arg("b") = py::none(), py::kw_only(),
           py::arg("w") = py::none(), py::arg("wq") = py::none(), py::arg("mu") = 0.0,
           py::arg("lb") = py::none(), py::arg("ub") = py::none(), py::arg("A") = py::none(),
           py::arg("lA") = py::none(), py::arg("uA") = py::none(), py::arg("ne") = 0,
           py::arg("E") = py::none(), py::arg("lE") = py::none(), py::arg("uE") = py::none(),
           py::arg("wE") = py::none())
      .def_readonly("n", &Problem::n)
      .def_readonly("m", &Problem::m)
      .def_readonly("ne", &Problem::ne)
      .def_readonly("ni", &Problem::ni)
      .def_readonly("mu", &Problem::mu)
      .def_property_readonly(
          "J",
          [](const Problem& p) {
            return Eigen::Map<const Eigen::Matrix<double, -1, -1, 1>>(p.J.data(), p.m, p.n).eval();
          })
      .def_property_readonly("b", [](const Problem& p) { return head(p.b, p.m); })
      .def_property_readonly("lb", [](const Problem& p) { return head(p.lb, p.n); })
      .def_property_readonly("ub", [](const Problem& p) { return head(p.ub, p.n); });

  py::class_<SolveResult>(m, "Result", "A solve's outcome; arrays are copies.")
      .def_property_readonly("status", [](const SolveResult& r) { return r.result.status; })
      .def_property_readonly("fault", [](const SolveResult& r) { return r.result.fault; })
      .def_property_readonly("iterations", [](const SolveResult& r) { return r.result.iterations; })
      .def_property_readonly("regularized",
                             [](const SolveResult& r) { return r.result.regularized; })
      .def_property_readonly("objective", [](const SolveResult& r) { return r.result.objective; })
      .def_property_readonly("max_violation",
                             [](const SolveResult& r) { return r.result.max_violation; })
      .def_property_readonly("x", [](const SolveResult& r) { return head(r.result.x, r.n); })
      .def_property_readonly("soft_residual",
                             [](const SolveResult& r) { return head(r.result.soft_residual, r.m); })
      .def_property_readonly(
          "row_value", [](const SolveResult& r) { return head(r.result.row_value, r.m_general); })
      .def_property_readonly(
          "bound_multiplier",
          [](const SolveResult& r) { return head(r.result.bound_multiplier, r.n); })
      .def_property_readonly(
          "row_multiplier",
          [](const SolveResult& r) { return head(r.result.row_multiplier, r.m_general); })
      .def("ok", [](const SolveResult& r) { return r.result.ok(); })
      .def("describe", [](const SolveResult& r) {
        char buf[256];
        qp::describe(r.result, buf, sizeof buf);
        return std::string(buf);
      });

  py::class_<qp::Solver>(m, "Solver",
                         "Allocates for problems up to `dims`; solves are warm or cold.")
      .def(py::init<qp::Dimensions, qp::Settings>(), py::arg("dims"),
           py::arg("settings") = qp::Settings{})
      .def(
          "solve", [](qp::Solver& s, const Problem& p) { return cut(s.solve(p.view()), p); },
          py::arg("problem"), "Solves from an empty working set.")
      .def(
          "solve_warm",
          [](qp::Solver& s, const Problem& p) { return cut(s.solve_warm(p.view()), p); },
          py::arg("problem"), "Solves from the previous solve's working set.")
      .def(
          "validate",
          [](const qp::Solver& s, const Problem& p) {
            qp::Fault f;
            const qp::SolveStatus st = s.validate(p.view(), &f);
            return std::make_pair(st, f);
          },
          py::arg("problem"))
      .def("iteration_bound", &qp::Solver::iteration_bound)
      .def("dimensions", &qp::Solver::dimensions, py::return_value_policy::copy);

  m.def(
      "solve",
      [](const Problem& p, const qp::Settings& settings) {
        qp::Solver s({p.n, p.m, p.ne + p.ni, p.me}, settings);
        return cut(s.solve(p.view()), p);
      },
      py::arg("problem"), py::arg("settings") = qp::Settings{},
      "Solves one problem with a solver of its size.");

  py::class_<qp::Instance>(m, "Instance")
      .def_readonly("index", &qp::Instance::index)
      .def_readonly("problem", &qp::Instance::problem)
      .def_property_readonly("xref",
                             [](const qp::Instance& i) { return head(i.xref, i.problem.n); })
      .def_readonly("fref", &qp::Instance::fref);
  py::class_<qp::InstanceFile>(m, "InstanceFile")
      .def_readonly("family", &qp::InstanceFile::family)
      .def_readonly("kind", &qp::InstanceFile::kind)
      .def_readonly("dt", &qp::InstanceFile::dt)
      .def_readonly("instances", &qp::InstanceFile::instances);
  m.def("read_instance_file", &qp::read_instance_file, py::arg("path"));
}

}  // namespace baton::python
