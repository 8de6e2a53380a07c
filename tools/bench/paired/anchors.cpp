// The speed anchors behind a C interface, for the paired timing program (paired.rs): Pinocchio
// 4.1's algorithms as the anchors' bench.cpp calls them, and the CasADi-generated regressors
// present in the anchors' folder. Built by tools/bench/paired.sh with the anchors' own flags
// (-O3 -march=native, Eigen's explicit vectorisation off: see their pinocchio/build.sh). A
// development tool: nothing at build or test time compiles it.
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <cstring>

namespace pin = pinocchio;
typedef long long int casadi_int;
typedef int (*casadi_fn)(const double **, double **, casadi_int *, double *, int);

// The CasADi functions casadi/build.sh may have generated; weak, so that a robot whose C is
// absent resolves to null instead of failing the link.
#define CASADI_DECL(NAME)                                                                      \
  extern "C" int NAME##_regressor(const double **, double **, casadi_int *, double *, int)    \
      __attribute__((weak));                                                                   \
  extern "C" int NAME##_regressor_work(casadi_int *, casadi_int *, casadi_int *, casadi_int *) \
      __attribute__((weak));                                                                   \
  extern "C" const casadi_int * NAME##_regressor_sparsity_out(casadi_int) __attribute__((weak));
CASADI_DECL(ur10)
CASADI_DECL(talos_full_v2)

// The regressor of ROBOT from CasADi: its function, work sizes and output shape (dense when
// *dense == 1; the CCS sparsity is not handled, 0 then). Returns 0 when present.
extern "C" int fa_casadi_lookup(const char * robot, casadi_fn * f, casadi_int * sz_iw,
                                casadi_int * sz_w, casadi_int * nrow, casadi_int * ncol, int * dense)
{
  int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *) = nullptr;
  const casadi_int * (*sparsity)(casadi_int) = nullptr;
#define CASADI_CASE(NAME)                                                                      \
  if (std::strcmp(robot, #NAME) == 0 && NAME##_regressor)                                      \
  {                                                                                            \
    *f = NAME##_regressor;                                                                     \
    work = NAME##_regressor_work;                                                              \
    sparsity = NAME##_regressor_sparsity_out;                                                  \
  }
  CASADI_CASE(ur10)
  CASADI_CASE(talos_full_v2)
  if (!work || !sparsity) return 1;
  casadi_int sz_arg, sz_res;
  work(&sz_arg, &sz_res, sz_iw, sz_w);
  const casadi_int * sp = sparsity(0);
  *nrow = sp[0];
  *ncol = sp[1];
  *dense = sp[2] == 1;
  return 0;
}

struct Pin
{
  pin::Model model;
  pin::Data * data;
  Eigen::MatrixXd J;
  pin::FrameIndex fid;
};

// Pinocchio's model of URDF (a free flyer at the root when ff), gravity -9.81 z as the anchors
// set it. Null when the URDF does not load.
extern "C" void * fa_pin_new(const char * urdf, int ff, int * nq, int * nv)
{
  try
  {
    Pin * p = new Pin;
    if (ff)
      pin::urdf::buildModel(urdf, pin::JointModelFreeFlyer(), p->model);
    else
      pin::urdf::buildModel(urdf, p->model);
    p->model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
    p->data = new pin::Data(p->model);
    p->J = Eigen::MatrixXd::Zero(6, p->model.nv);
    p->fid = (pin::FrameIndex)(p->model.nframes - 1);
    *nq = p->model.nq;
    *nv = p->model.nv;
    return p;
  }
  catch (...)
  {
    return nullptr;
  }
}

typedef Eigen::Map<const Eigen::VectorXd> CVec;
#define Q CVec(q, p->model.nq)
#define V CVec(v, p->model.nv)
#define X CVec(x, p->model.nv)
#define P Pin * p = (Pin *)h; pin::Data & d = *p->data;

// One call each, as the anchors' bench.cpp makes it; the return value keeps the call alive.
extern "C" double fa_pin_rnea(void * h, const double * q, const double * v, const double * x)
{ P pin::rnea(p->model, d, Q, V, X); return d.tau[0]; }
extern "C" double fa_pin_regressor(void * h, const double * q, const double * v, const double * x)
{ P pin::computeJointTorqueRegressor(p->model, d, Q, V, X); return d.jointTorqueRegressor(0, 0); }
extern "C" double fa_pin_crba(void * h, const double * q, const double *, const double *)
{ P pin::crba(p->model, d, Q); return d.M(0, 0); }
extern "C" double fa_pin_gravity(void * h, const double * q, const double *, const double *)
{ P pin::computeGeneralizedGravity(p->model, d, Q); return d.g[0]; }
extern "C" double fa_pin_nle(void * h, const double * q, const double * v, const double *)
{ P pin::nonLinearEffects(p->model, d, Q, V); return d.nle[0]; }
extern "C" double fa_pin_coriolis(void * h, const double * q, const double * v, const double *)
{ P pin::computeCoriolisMatrix(p->model, d, Q, V); return d.C(0, 0); }
extern "C" double fa_pin_aba(void * h, const double * q, const double * v, const double * x)
{ P pin::aba(p->model, d, Q, V, X); return d.ddq[0]; }
extern "C" double fa_pin_frame_jacobian(void * h, const double * q, const double *, const double *)
{
  P pin::computeJointJacobians(p->model, d, Q);
  pin::updateFramePlacements(p->model, d);
  p->J.setZero();
  pin::getFrameJacobian(p->model, d, p->fid, pin::LOCAL, p->J);
  return p->J(0, 0);
}

// The result of the last call of kind WHAT, row-major into out if it holds it (cap entries): 0
// rnea (nv), 1 regressor (nv x 10 njoints), 2 crba (nv x nv, the upper triangle mirrored), 3
// gravity, 4 nle, 5 coriolis (nv x nv), 6 aba (nv), 7 frame_jacobian (6 x nv). Returns its size.
extern "C" size_t fa_pin_result(void * h, int what, double * out, size_t cap)
{
  P Eigen::MatrixXd m;
  switch (what)
  {
  case 0: m = d.tau; break;
  case 1: m = d.jointTorqueRegressor; break;
  case 2: m = d.M; m.triangularView<Eigen::StrictlyLower>() = m.transpose(); break;
  case 3: m = d.g; break;
  case 4: m = d.nle; break;
  case 5: m = d.C; break;
  case 6: m = d.ddq; break;
  default: m = p->J; break;
  }
  const size_t n = (size_t)(m.rows() * m.cols());
  if (n <= cap)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) out[r * m.cols() + c] = m(r, c);
  return n;
}
