// wip_pin._reduced_kkt: ReducedDynamics.accelerations as one compiled call (see wip_pin/compiled.py).
//
//   bind(model, data, S, A, wheel_slots, nu_index, velocity) -> accelerations(q, nu, tau) -> (3,) ndarray
//
// model / data: the boost.python-wrapped pinocchio::Model / pinocchio::Data of the pin wheel,
// extracted once, at bind time, through the boost.python converter registry of the shared
// libboost_python311.so; the returned function keeps the Python objects alive.
// Per call, the same steps as the Python evaluator (wip_pin/dynamics.py, _bind_accelerations):
// v = S nu, written into velocity (ReducedDynamics.velocity); B tau in the wheel slots; crba (with the
// lower triangle filled, as pin.crba's binding does); nonLinearEffects(q, v); the KKT
// forwardDynamics(B tau, A, 0, 0) from data.M and data.nle; returns a[nu_index], a new array.
// The Python binding's argument conversions and the numpy around the three calls are what it saves.
//
//   truth_batch(model, data, q, v, shifted, left, right, axle, M, h, g, potential, centers,
//               center_velocities, axle_velocity, stencil) -> None
//   energies_batch(model, data, q, v, kinetic, potential) -> None
//
// The per-state Pinocchio loops of wip_pin.paper.truth.Truth (__init__ and energies_at): the same
// C++ functions of libpinocchio_default in the same order as the Python loops call them through
// the bindings, written into preallocated float64 C-contiguous arrays (every one checked for dtype,
// shape, contiguity, alignment and, for the outputs, writability before any is touched).

#define PY_SSIZE_T_CLEAN
#include <Python.h>


#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL wip_reduced_kkt_ARRAY_API
#include <numpy/arrayobject.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/contact-dynamics.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/check-data.hpp>

#include <boost/python/extract.hpp>
#include <boost/python/object.hpp>

#include <exception>

// The pin wheel (manylinux_2_28, x86-64 baseline: SSE2, no AVX) was built with Eigen's default
// 16-byte alignment; fixed-size members of Model/Data (SE3, Motion, Inertia, ...) and their
// aligned_allocator vectors must have the same layout here: refuse to build otherwise (e.g. under
// CFLAGS=-march=native, which raises EIGEN_MAX_*ALIGN_BYTES to 32/64).
static_assert(EIGEN_MAX_STATIC_ALIGN_BYTES == 16 && EIGEN_MAX_ALIGN_BYTES == 16,
              "Eigen alignment differs from the pin wheel's (16): do not build with -mavx/-march=native");
static_assert(EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4, "Eigen 3.4.x expected");
#include <initializer_list>
#include <new>
#include <string>

namespace
{
  using Eigen::MatrixXd;
  using Eigen::VectorXd;

  struct State
  {
    PyObject_HEAD
    PyObject * model_obj;  // strong references: keep the C++ objects alive
    PyObject * data_obj;
    PyObject * velocity_obj;  // the (nv,) float64 array v = S nu is written to (ReducedDynamics.velocity)
    const pinocchio::Model * model;
    pinocchio::Data * data;
    Eigen::MatrixXd S;      // nv x 3
    Eigen::MatrixXd A;      // nc x nv
    Eigen::VectorXd gamma;  // nc, zero
    double * v;             // nv, the data of velocity_obj
    Eigen::VectorXd tau_gen;  // nv, zero but the wheel slots
    Py_ssize_t left, right;
    Py_ssize_t nu_index[3];
    Py_ssize_t nq, nv;
  };

  void State_dealloc(PyObject * self)
  {
    State * st = reinterpret_cast<State *>(self);
    Py_XDECREF(st->model_obj);
    Py_XDECREF(st->data_obj);
    Py_XDECREF(st->velocity_obj);
    st->S.~MatrixXd();
    st->A.~MatrixXd();
    st->gamma.~VectorXd();
    st->tau_gen.~VectorXd();
    Py_TYPE(self)->tp_free(self);
  }

  PyTypeObject StateType = {PyVarObject_HEAD_INIT(NULL, 0)};

  // A contiguous float64 1-d array of length n: its data, or NULL (with *tmp set to a converted copy
  // owned by the caller, or an exception set).
  inline const double * as_vector(PyObject * obj, Py_ssize_t n, const char * name, PyObject ** tmp)
  {
    if (
      PyArray_CheckExact(obj)
      && PyArray_TYPE(reinterpret_cast<PyArrayObject *>(obj)) == NPY_DOUBLE
      && PyArray_NDIM(reinterpret_cast<PyArrayObject *>(obj)) == 1
      && PyArray_IS_C_CONTIGUOUS(reinterpret_cast<PyArrayObject *>(obj))
      && PyArray_ISALIGNED(reinterpret_cast<PyArrayObject *>(obj)))
    {
      if (PyArray_DIM(reinterpret_cast<PyArrayObject *>(obj), 0) != n)
      {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd values", name, n);
        return NULL;
      }
      return static_cast<const double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(obj)));
    }
    // slow path: anything array-like
    PyObject * arr = PyArray_FROMANY(obj, NPY_DOUBLE, 1, 1, NPY_ARRAY_IN_ARRAY);
    if (!arr)
      return NULL;
    if (PyArray_DIM(reinterpret_cast<PyArrayObject *>(arr), 0) != n)
    {
      Py_DECREF(arr);
      PyErr_Format(PyExc_ValueError, "%s: expected %zd values", name, n);
      return NULL;
    }
    *tmp = arr;
    return static_cast<const double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(arr)));
  }

  PyObject * accelerations(PyObject * self, PyObject * const * args, Py_ssize_t nargs)
  {
    if (nargs != 3)
    {
      PyErr_SetString(PyExc_TypeError, "accelerations(q, nu, tau) takes 3 arguments");
      return NULL;
    }
    State * st = reinterpret_cast<State *>(self);
    PyObject *tq = NULL, *tn = NULL, *tt = NULL, *out = NULL;
    const double *q, *nu, *tau;
    if (
      !(q = as_vector(args[0], st->nq, "q", &tq)) || !(nu = as_vector(args[1], 3, "nu", &tn))
      || !(tau = as_vector(args[2], 2, "tau", &tt)))
      goto done;
    try
    {
      const pinocchio::Model & model = *st->model;
      pinocchio::Data & data = *st->data;
      Eigen::Map<Eigen::VectorXd> v(st->v, st->nv);
      v.noalias() = st->S * Eigen::Map<const Eigen::Vector3d>(nu);
      st->tau_gen[st->left] = tau[0];
      st->tau_gen[st->right] = tau[1];
      const Eigen::Map<const Eigen::VectorXd> q_map(q, st->nq);
      const Eigen::Ref<const Eigen::VectorXd> q_ref(q_map), v_ref(v);
      // the instantiations compiled into libpinocchio_default (Ref<const VectorXd> arguments)
      pinocchio::crba(model, data, q_ref, pinocchio::Convention::LOCAL);
      // as the Python binding of crba: the strict lower triangle from the upper one
      data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
      pinocchio::nonLinearEffects(model, data, q_ref, v_ref);
      const Eigen::VectorXd & a =
        pinocchio::forwardDynamics(model, data, st->tau_gen, st->A, st->gamma, 0.0);
      npy_intp dim = 3;
      out = PyArray_SimpleNew(1, &dim, NPY_DOUBLE);
      if (out)
      {
        double * o = static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(out)));
        o[0] = a[st->nu_index[0]];
        o[1] = a[st->nu_index[1]];
        o[2] = a[st->nu_index[2]];
      }
    }
    catch (const std::exception & e)
    {
      Py_CLEAR(out);
      PyErr_SetString(PyExc_ValueError, e.what());
    }
    catch (...)
    {
      Py_CLEAR(out);
      PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
    }
  done:
    Py_XDECREF(tq);
    Py_XDECREF(tn);
    Py_XDECREF(tt);
    return out;
  }

  PyMethodDef accelerations_def = {
    "accelerations", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(accelerations)),
    METH_FASTCALL, "accelerations(q, nu, tau) -> nu_dot (3,)"};

  // A float64 C-contiguous copy of obj as a (rows, cols) Eigen matrix; false with an exception set.
  bool to_matrix(PyObject * obj, Eigen::MatrixXd & out, const char * name)
  {
    PyObject * arr = PyArray_FROMANY(obj, NPY_DOUBLE, 2, 2, NPY_ARRAY_IN_ARRAY);
    if (!arr)
      return false;
    PyArrayObject * a = reinterpret_cast<PyArrayObject *>(arr);
    const Py_ssize_t r = PyArray_DIM(a, 0), c = PyArray_DIM(a, 1);
    out = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      static_cast<const double *>(PyArray_DATA(a)), r, c);
    Py_DECREF(arr);
    (void)name;
    return true;
  }

  // model / data of a call, or false with an exception set; data must be consistent with model
  // (sizes), since the algorithms index data's vectors by model's joints.
  bool model_data(PyObject * model_obj, PyObject * data_obj, const pinocchio::Model *& model,
                  pinocchio::Data *& data)
  {
    try
    {
      boost::python::extract<const pinocchio::Model &> em(model_obj);
      boost::python::extract<pinocchio::Data &> ed(data_obj);
      if (!em.check() || !ed.check())
      {
        PyErr_SetString(PyExc_TypeError, "model, data: a pinocchio.Model and a pinocchio.Data");
        return false;
      }
      model = &em();
      data = &ed();
    }
    catch (...)
    {
      PyErr_SetString(PyExc_TypeError, "model, data: extraction failed");
      return false;
    }
    if (!pinocchio::checkData(*model, *data))
    {
      PyErr_SetString(PyExc_ValueError, "data is not consistent with model");
      return false;
    }
    return true;
  }

  PyObject * bind(PyObject *, PyObject * const * args, Py_ssize_t nargs)
  {
    if (nargs != 7)
    {
      PyErr_SetString(PyExc_TypeError, "bind(model, data, S, A, wheel_slots, nu_index, velocity)");
      return NULL;
    }
    const pinocchio::Model * model;
    pinocchio::Data * data;
    if (!model_data(args[0], args[1], model, data))
      return NULL;
    State * st = PyObject_New(State, &StateType);
    if (!st)
      return NULL;
    st->model_obj = NULL;
    st->data_obj = NULL;
    st->velocity_obj = NULL;
    new (&st->S) Eigen::MatrixXd();
    new (&st->A) Eigen::MatrixXd();
    new (&st->gamma) Eigen::VectorXd();
    new (&st->tau_gen) Eigen::VectorXd();
    PyObject * self = reinterpret_cast<PyObject *>(st);
    Py_INCREF(args[0]);
    st->model_obj = args[0];
    Py_INCREF(args[1]);
    st->data_obj = args[1];
    st->model = model;
    st->data = data;
    st->nq = model->nq;
    st->nv = model->nv;
    if (!to_matrix(args[2], st->S, "S") || !to_matrix(args[3], st->A, "A"))
    {
      Py_DECREF(self);
      return NULL;
    }
    if (st->S.rows() != st->nv || st->S.cols() != 3 || st->A.cols() != st->nv)
    {
      Py_DECREF(self);
      PyErr_SetString(PyExc_ValueError, "S must be (nv, 3) and A (nc, nv)");
      return NULL;
    }
    if (!PyArg_ParseTuple(args[4], "nn", &st->left, &st->right))
    {
      Py_DECREF(self);
      return NULL;
    }
    PyObject * idx = PySequence_Fast(args[5], "nu_index: a sequence of 3 ints");
    if (!idx || PySequence_Fast_GET_SIZE(idx) != 3)
    {
      Py_XDECREF(idx);
      Py_DECREF(self);
      if (!PyErr_Occurred())
        PyErr_SetString(PyExc_ValueError, "nu_index: 3 indices");
      return NULL;
    }
    for (int i = 0; i < 3; ++i)
      st->nu_index[i] = PyNumber_AsSsize_t(PySequence_Fast_GET_ITEM(idx, i), PyExc_IndexError);
    Py_DECREF(idx);
    if (PyErr_Occurred())
    {
      Py_DECREF(self);
      return NULL;
    }
    for (Py_ssize_t i : {st->left, st->right, st->nu_index[0], st->nu_index[1], st->nu_index[2]})
      if (i < 0 || i >= st->nv)
      {
        Py_DECREF(self);
        PyErr_SetString(PyExc_IndexError, "index out of range(nv)");
        return NULL;
      }
    st->gamma = Eigen::VectorXd::Zero(st->A.rows());
    PyObject * vel = args[6];
    if (
      !PyArray_CheckExact(vel) || PyArray_TYPE(reinterpret_cast<PyArrayObject *>(vel)) != NPY_DOUBLE
      || PyArray_NDIM(reinterpret_cast<PyArrayObject *>(vel)) != 1
      || PyArray_DIM(reinterpret_cast<PyArrayObject *>(vel), 0) != st->nv
      || !PyArray_IS_C_CONTIGUOUS(reinterpret_cast<PyArrayObject *>(vel))
      || !PyArray_ISALIGNED(reinterpret_cast<PyArrayObject *>(vel))
      || !PyArray_ISWRITEABLE(reinterpret_cast<PyArrayObject *>(vel)))
    {
      Py_DECREF(self);
      PyErr_SetString(PyExc_ValueError, "velocity: a writable contiguous float64 (nv,) ndarray");
      return NULL;
    }
    Py_INCREF(vel);
    st->velocity_obj = vel;  // holds its buffer (resize() of a referenced array raises)
    st->v = static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(vel)));
    st->tau_gen = Eigen::VectorXd::Zero(st->nv);
    PyObject * fn = PyCFunction_NewEx(&accelerations_def, self, NULL);
    Py_DECREF(self);
    return fn;
  }


  // The data of obj if it is a float64, C-contiguous, aligned ndarray of exactly these dimensions
  // (and writable when asked); NULL with a ValueError otherwise.
  double * checked_array(PyObject * obj, std::initializer_list<npy_intp> dims, bool writable,
                         const char * name)
  {
    std::string shape = "(";
    for (npy_intp d : dims)
      shape += std::to_string(d) + ",";
    shape += ")";
    if (!PyArray_Check(obj))
    {
      PyErr_Format(PyExc_ValueError, "%s: expected a float64 ndarray of shape %s", name, shape.c_str());
      return NULL;
    }
    PyArrayObject * a = reinterpret_cast<PyArrayObject *>(obj);
    bool ok = PyArray_TYPE(a) == NPY_DOUBLE && PyArray_NDIM(a) == static_cast<int>(dims.size())
              && PyArray_IS_C_CONTIGUOUS(a) && PyArray_ISALIGNED(a) && (!writable || PyArray_ISWRITEABLE(a));
    int k = 0;
    for (npy_intp d : dims)
    {
      if (!ok)
        break;
      ok = PyArray_DIM(a, k++) == d;
    }
    if (!ok)
    {
      PyErr_Format(PyExc_ValueError, "%s: expected a %sC-contiguous float64 ndarray of shape %s", name,
                   writable ? "writable " : "", shape.c_str());
      return NULL;
    }
    return static_cast<double *>(PyArray_DATA(a));
  }

  // Rows of a 2-d float64 array (its first dimension), or -1 with a ValueError.
  npy_intp leading_dimension(PyObject * obj, const char * name)
  {
    if (!PyArray_Check(obj) || PyArray_NDIM(reinterpret_cast<PyArrayObject *>(obj)) != 2)
    {
      PyErr_Format(PyExc_ValueError, "%s: expected a 2-d float64 ndarray", name);
      return -1;
    }
    return PyArray_DIM(reinterpret_cast<PyArrayObject *>(obj), 0);
  }

  // A frame index of model, or false with an exception set.
  bool frame_index(PyObject * obj, const pinocchio::Model & model, pinocchio::FrameIndex & out,
                   const char * name)
  {
    const Py_ssize_t i = PyNumber_AsSsize_t(obj, PyExc_OverflowError);
    if (i == -1 && PyErr_Occurred())
      return false;
    if (i < 0 || i >= static_cast<Py_ssize_t>(model.nframes))
    {
      PyErr_Format(PyExc_ValueError, "%s: frame index %zd not in range(%d)", name, i, model.nframes);
      return false;
    }
    out = static_cast<pinocchio::FrameIndex>(i);
    return true;
  }

  typedef Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> RowMatrixXd;

  // crba as its Python binding: the upper triangle, then the strict lower one from it.
  inline const Eigen::MatrixXd & crba_symmetric(const pinocchio::Model & model, pinocchio::Data & data,
                                               const Eigen::Ref<const Eigen::VectorXd> & q)
  {
    pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    return data.M;
  }

  PyObject * truth_batch(PyObject *, PyObject * const * args, Py_ssize_t nargs)
  {
    if (nargs != 16)
    {
      PyErr_SetString(PyExc_TypeError,
                      "truth_batch(model, data, q, v, shifted, left, right, axle, M, h, g, potential, "
                      "centers, center_velocities, axle_velocity, stencil) takes 16 arguments");
      return NULL;
    }
    const pinocchio::Model * model_ptr;
    pinocchio::Data * data_ptr;
    if (!model_data(args[0], args[1], model_ptr, data_ptr))
      return NULL;
    const pinocchio::Model & model = *model_ptr;
    pinocchio::Data & data = *data_ptr;
    const npy_intp nq = model.nq, nv = model.nv;
    const npy_intp n = leading_dimension(args[2], "q");
    if (n < 0)
      return NULL;
    pinocchio::FrameIndex frames[3];
    const double *q, *v, *shifted;
    double *M, *h, *g, *potential, *centers, *center_velocities, *axle_velocity, *stencil;
    if (
      !(q = checked_array(args[2], {n, nq}, false, "q")) || !(v = checked_array(args[3], {n, nv}, false, "v"))
      || !(shifted = checked_array(args[4], {4, n, nq}, false, "shifted"))
      || !frame_index(args[5], model, frames[0], "left") || !frame_index(args[6], model, frames[1], "right")
      || !frame_index(args[7], model, frames[2], "axle")
      || !(M = checked_array(args[8], {n, nv, nv}, true, "M")) || !(h = checked_array(args[9], {n, nv}, true, "h"))
      || !(g = checked_array(args[10], {n, nv}, true, "g"))
      || !(potential = checked_array(args[11], {n}, true, "potential"))
      || !(centers = checked_array(args[12], {n, 2, 3}, true, "centers"))
      || !(center_velocities = checked_array(args[13], {n, 2, 3}, true, "center_velocities"))
      || !(axle_velocity = checked_array(args[14], {n, 3}, true, "axle_velocity"))
      || !(stencil = checked_array(args[15], {4, n, nv, nv}, true, "stencil")))
      return NULL;
    try
    {
      const pinocchio::ReferenceFrame world = pinocchio::LOCAL_WORLD_ALIGNED;
      for (npy_intp i = 0; i < n; ++i)
      {
        // the order of the Python loop (wip_pin/paper/truth.py)
        const Eigen::Map<const Eigen::VectorXd> q_map(q + i * nq, nq), v_map(v + i * nv, nv);
        const Eigen::Ref<const Eigen::VectorXd> qi(q_map), vi(v_map);
        Eigen::Map<RowMatrixXd>(M + i * nv * nv, nv, nv) = crba_symmetric(model, data, qi);
        Eigen::Map<Eigen::VectorXd>(h + i * nv, nv) = pinocchio::nonLinearEffects(model, data, qi, vi);
        Eigen::Map<Eigen::VectorXd>(g + i * nv, nv) = pinocchio::computeGeneralizedGravity(model, data, qi);
        pinocchio::forwardKinematics(model, data, qi, vi);
        potential[i] = pinocchio::computePotentialEnergy(model, data);
        for (int k = 0; k < 2; ++k)
          Eigen::Map<Eigen::Vector3d>(centers + (i * 2 + k) * 3) =
            pinocchio::updateFramePlacement(model, data, frames[k]).translation();
        for (int k = 0; k < 2; ++k)
          Eigen::Map<Eigen::Vector3d>(center_velocities + (i * 2 + k) * 3) =
            pinocchio::getFrameVelocity(model, data, frames[k], world).linear();
        Eigen::Map<Eigen::Vector3d>(axle_velocity + i * 3) =
          pinocchio::getFrameVelocity(model, data, frames[2], world).linear();
        for (npy_intp k = 0; k < 4; ++k)
        {
          const Eigen::Map<const Eigen::VectorXd> s_map(shifted + (k * n + i) * nq, nq);
          const Eigen::Ref<const Eigen::VectorXd> si(s_map);
          Eigen::Map<RowMatrixXd>(stencil + (k * n + i) * nv * nv, nv, nv) = crba_symmetric(model, data, si);
        }
      }
    }
    catch (const std::exception & e)
    {
      PyErr_SetString(PyExc_ValueError, e.what());
      return NULL;
    }
    catch (...)
    {
      PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
      return NULL;
    }
    Py_RETURN_NONE;
  }

  PyObject * energies_batch(PyObject *, PyObject * const * args, Py_ssize_t nargs)
  {
    if (nargs != 6)
    {
      PyErr_SetString(PyExc_TypeError, "energies_batch(model, data, q, v, kinetic, potential) takes 6 arguments");
      return NULL;
    }
    const pinocchio::Model * model_ptr;
    pinocchio::Data * data_ptr;
    if (!model_data(args[0], args[1], model_ptr, data_ptr))
      return NULL;
    const pinocchio::Model & model = *model_ptr;
    pinocchio::Data & data = *data_ptr;
    const npy_intp nq = model.nq, nv = model.nv;
    const npy_intp n = leading_dimension(args[2], "q");
    if (n < 0)
      return NULL;
    const double *q, *v;
    double *kinetic, *potential;
    if (
      !(q = checked_array(args[2], {n, nq}, false, "q")) || !(v = checked_array(args[3], {n, nv}, false, "v"))
      || !(kinetic = checked_array(args[4], {n}, true, "kinetic"))
      || !(potential = checked_array(args[5], {n}, true, "potential")))
      return NULL;
    try
    {
      for (npy_intp i = 0; i < n; ++i)
      {
        const Eigen::Map<const Eigen::VectorXd> q_map(q + i * nq, nq), v_map(v + i * nv, nv);
        const Eigen::Ref<const Eigen::VectorXd> qi(q_map), vi(v_map);
        pinocchio::forwardKinematics(model, data, qi, vi);
        kinetic[i] = pinocchio::computeKineticEnergy(model, data);
        potential[i] = pinocchio::computePotentialEnergy(model, data);
      }
    }
    catch (const std::exception & e)
    {
      PyErr_SetString(PyExc_ValueError, e.what());
      return NULL;
    }
    catch (...)
    {
      PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
      return NULL;
    }
    Py_RETURN_NONE;
  }

  PyMethodDef module_methods[] = {
    {"bind", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(bind)), METH_FASTCALL,
     "bind(model, data, S, A, wheel_slots, nu_index, velocity) -> accelerations(q, nu, tau)"},
    {"truth_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(truth_batch)),
     METH_FASTCALL,
     "truth_batch(model, data, q, v, shifted, left, right, axle, M, h, g, potential, centers, "
     "center_velocities, axle_velocity, stencil) -> None"},
    {"energies_batch", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(energies_batch)),
     METH_FASTCALL, "energies_batch(model, data, q, v, kinetic, potential) -> None"},
    {NULL, NULL, 0, NULL}};

  PyModuleDef module_def = {PyModuleDef_HEAD_INIT, "_reduced_kkt", NULL, -1, module_methods};

} // namespace

PyMODINIT_FUNC PyInit__reduced_kkt(void)
{
  import_array();
  StateType.tp_name = "_reduced_kkt.State";
  StateType.tp_basicsize = sizeof(State);
  StateType.tp_dealloc = State_dealloc;
  StateType.tp_flags = Py_TPFLAGS_DEFAULT;
  if (PyType_Ready(&StateType) < 0)
    return NULL;
  // the converters of pinocchio.Model / Data are registered when pinocchio is imported
  PyObject * pin = PyImport_ImportModule("pinocchio");
  if (!pin)
    return NULL;
  Py_DECREF(pin);
  PyObject * m = PyModule_Create(&module_def);
  if (!m)
    return NULL;
  // the versions compiled against: the caller compares them with the runtime pinocchio's
  if (
    PyModule_AddStringConstant(m, "PINOCCHIO_VERSION", PINOCCHIO_VERSION) < 0
    || PyModule_AddStringConstant(m, "EIGEN_VERSION",
         (std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "."
          + std::to_string(EIGEN_MINOR_VERSION)).c_str()) < 0)
  {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
