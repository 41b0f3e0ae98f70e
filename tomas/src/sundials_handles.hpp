// RAII owners of SUNDIALS objects and the return-code check used by the CVODES wrapper.
// (SUNDIALS' own sundials_context.hpp shows the shape; we add vectors, matrices, solvers, memory.)
#pragma once

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <memory>
#include <string>

#include "silo/core/error.hpp"

namespace silo::tomas::detail {

/// Throws NumericalError("<function> failed (flag N): <last CVODE message>") when flag < 0.
inline void CheckFlag(int flag, const char* function, const std::string& last_message) {
  if (flag < 0) {
    throw NumericalError(std::string(function) + " failed (flag " + std::to_string(flag) + ")" +
                         (last_message.empty() ? std::string() : ": " + last_message));
  }
}

/// Throws NumericalError if a SUNDIALS constructor returned null.
template <class T>
T CheckCreated(T ptr, const char* function) {
  if (ptr == nullptr)
    throw NumericalError(std::string(function) + " returned NULL (out of memory?)");
  return ptr;
}

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<_generic_N_Vector, VectorDeleter>;
using MatrixPtr = std::unique_ptr<_generic_SUNMatrix, MatrixDeleter>;
using SolverPtr = std::unique_ptr<_generic_SUNLinearSolver, SolverDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

/// An array of N_Vectors cloned from a template (for sensitivities).
class VectorArray {
 public:
  VectorArray(int count, N_Vector like)
      : count_(count), vectors_(count > 0 ? N_VCloneVectorArray(count, like) : nullptr) {
    if (count > 0 && vectors_ == nullptr) throw NumericalError("N_VCloneVectorArray returned NULL");
  }
  ~VectorArray() {
    if (vectors_ != nullptr) N_VDestroyVectorArray(vectors_, count_);
  }
  VectorArray(const VectorArray&) = delete;
  VectorArray& operator=(const VectorArray&) = delete;
  N_Vector* get() const { return vectors_; }
  N_Vector operator[](int i) const { return vectors_[i]; }

 private:
  int count_;
  N_Vector* vectors_;
};

inline ContextPtr MakeContext() {
  SUNContext ctx = nullptr;
  CheckFlag(SUNContext_Create(nullptr, &ctx), "SUNContext_Create", "");
  return ContextPtr(ctx);
}

}  // namespace silo::tomas::detail
