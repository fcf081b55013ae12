#pragma once
// Shared by the binding files: numpy argument checks that name the argument, and the per-layer
// binding functions called from module.cpp.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Core>
#include <string>

#include "baton/expr/types.hpp"

namespace baton::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `value` as a C-contiguous float64 array with the given shape (−1: any length), converting
/// integer and float arrays and sequences. Throws TypeError for other dtypes or objects, and
/// ValueError for a wrong shape; both name `name`. No copy for a contiguous float64 array.
DoubleArray as_array(const py::handle& value, const char* name, Eigen::Index rows,
                     Eigen::Index cols = 0);

/// A vector of length n (−1: any) as an Eigen map into the array (valid while `keep` lives).
inline Eigen::Map<const Eigen::VectorXd> as_vector(const py::handle& value, const char* name,
                                                   Eigen::Index n, DoubleArray& keep) {
  keep = as_array(value, name, n);
  return {keep.data(), static_cast<Eigen::Index>(keep.size())};
}
Eigen::VectorXd to_vector(const py::handle& value, const char* name, Eigen::Index n);
expr::Vector3 to_vector3(const py::handle& value, const char* name);
expr::Matrix3 to_matrix3(const py::handle& value, const char* name);
/// A rotation matrix: 3×3 and orthonormal with det +1 to 1e-6 (ValueError naming `name`).
expr::Matrix3 to_rotation(const py::handle& value, const char* name);
/// A row-major m × n matrix (−1: any) as a flat vector; rows/cols receive the shape.
std::vector<double> to_matrix(const py::handle& value, const char* name, Eigen::Index rows,
                              Eigen::Index cols, Eigen::Index* out_rows, Eigen::Index* out_cols);

/// A 1-D float64 numpy copy of n doubles.
py::array_t<double> copy_array(const double* data, std::size_t n);

void bind_expr(py::module_& m);
void bind_model(py::module_& m);
void bind_task(py::module_& m);
void bind_qp(py::module_& m);
void bind_control(py::module_& m);
void bind_handover(py::module_& m);
void bind_sim(py::module_& m);

}  // namespace baton::python
