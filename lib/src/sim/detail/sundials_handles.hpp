#pragma once
/// RAII owners for the SUNDIALS objects: the only place that calls their create/free functions.
#include <stdexcept>
#include <string>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

namespace saunter::sim::detail {

/// Throws std::runtime_error (a broken invariant of ours, not a user error) on a failed call.
inline void sundials_check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("SUNDIALS call failed: ") + what + " returned " + std::to_string(flag));
}

class SunContext {
 public:
  SunContext() { sundials_check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create"); }
  ~SunContext() { SUNContext_Free(&ctx_); }
  SunContext(const SunContext&) = delete;
  SunContext& operator=(const SunContext&) = delete;
  operator SUNContext() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

class SunVector {
 public:
  SunVector(sunindextype n, SUNContext ctx) : v_(N_VNew_Serial(n, ctx)) {
    if (!v_) throw std::runtime_error("SUNDIALS: N_VNew_Serial failed");
  }
  ~SunVector() { N_VDestroy(v_); }
  SunVector(const SunVector&) = delete;
  SunVector& operator=(const SunVector&) = delete;
  operator N_Vector() const { return v_; }
  double* data() const { return N_VGetArrayPointer(v_); }

 private:
  N_Vector v_;
};

/// An array of `count` serial vectors cloned from a template (N_VCloneVectorArray), e.g. the
/// forward sensitivities.
class SunVectorArray {
 public:
  SunVectorArray(int count, N_Vector tmpl) : v_(N_VCloneVectorArray(count, tmpl)), count_(count) {
    if (!v_) throw std::runtime_error("SUNDIALS: N_VCloneVectorArray failed");
  }
  ~SunVectorArray() { N_VDestroyVectorArray(v_, count_); }
  SunVectorArray(const SunVectorArray&) = delete;
  SunVectorArray& operator=(const SunVectorArray&) = delete;
  operator N_Vector*() const { return v_; }
  int size() const { return count_; }
  double* data(int i) const { return N_VGetArrayPointer(v_[i]); }

 private:
  N_Vector* v_;
  int count_;
};

class CvodeMem {
 public:
  CvodeMem(int lmm, SUNContext ctx) : mem_(CVodeCreate(lmm, ctx)) {
    if (!mem_) throw std::runtime_error("SUNDIALS: CVodeCreate failed");
  }
  ~CvodeMem() { CVodeFree(&mem_); }
  CvodeMem(const CvodeMem&) = delete;
  CvodeMem& operator=(const CvodeMem&) = delete;
  operator void*() const { return mem_; }

 private:
  void* mem_;
};

class FixedPointSolver {
 public:
  FixedPointSolver(N_Vector y, SUNContext ctx) : s_(SUNNonlinSol_FixedPoint(y, 0, ctx)) {
    if (!s_) throw std::runtime_error("SUNDIALS: SUNNonlinSol_FixedPoint failed");
  }
  /// The fixed-point solver for `count` sensitivity systems shaped like y
  /// (SUNNonlinSol_FixedPointSens; count = Ns staggered, Ns + 1 simultaneous).
  FixedPointSolver(int count, N_Vector y, SUNContext ctx) : s_(SUNNonlinSol_FixedPointSens(count, y, 0, ctx)) {
    if (!s_) throw std::runtime_error("SUNDIALS: SUNNonlinSol_FixedPointSens failed");
  }
  ~FixedPointSolver() { SUNNonlinSolFree(s_); }
  FixedPointSolver(const FixedPointSolver&) = delete;
  FixedPointSolver& operator=(const FixedPointSolver&) = delete;
  operator SUNNonlinearSolver() const { return s_; }

 private:
  SUNNonlinearSolver s_;
};

}  // namespace saunter::sim::detail
