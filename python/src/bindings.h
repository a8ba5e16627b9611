// Private to the Python module: what its translation units share.
#pragma once

#include "lightwell/solve_job.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>

namespace lw::py_bindings {

namespace py = pybind11;

// A read-only numpy view of `count` records of `stride` bytes from `data`, each a row of
// `columns` values of T (columns = 0: a vector), kept alive by `owner`: no copy.
template <typename T>
py::array view(const void *data, std::size_t count, std::size_t stride, std::size_t columns, py::handle owner) {
  std::vector<py::ssize_t> shape{py::ssize_t(count)}, strides{py::ssize_t(stride)};
  if (columns > 0) shape.push_back(py::ssize_t(columns)), strides.push_back(py::ssize_t(sizeof(T)));
  // numpy wants a pointer even for no rows; a dummy one is never read.
  static const T none{};
  py::array a(py::dtype::of<T>(), shape, strides, count ? static_cast<const T *>(data) : &none, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// Per-patch RGB values (Eigen::Array3d, three packed doubles) as an N×3 view.
inline py::array rgb_view(const std::vector<Rgb> &v, py::handle owner) {
  static_assert(sizeof(Rgb) == 3 * sizeof(double), "Rgb must be three packed doubles");
  return view<double>(v.data(), v.size(), sizeof(Rgb), 3, owner);
}

// A patch mesh and what keeps it alive (a solution, for its leaves).
struct Patches {
  std::shared_ptr<const PatchMesh> mesh;
  MeshingStats stats;
};

// The running call's progress callback, for the length of a call that releases the GIL.
// Exceptions from the callback stop it being called and are raised when the call returns.
class ProgressScope {
public:
  explicit ProgressScope(py::object callback);
  ~ProgressScope();
  void rethrow();  // with the GIL held, after the work

private:
  struct State;
  std::shared_ptr<State> state_;
};

void bind_render(py::module_ &m);

}  // namespace lw::py_bindings
