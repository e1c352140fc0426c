#pragma once
// Direct static solve of the explicit grid's own operator with SuiteSparse CHOLMOD (spec §6 use 1).
//
// K = sum_z sum_t 0.5 A_t B_t^T C(theta) B_t (mixed discretisation off, spec §1.4) is assembled in
// compressed-column form (lower triangle) over the free DOFs; prescribed DOFs move to the
// right-hand side. The load is the persistent external force plus the in-situ stress forces -sum
// 0.5 A_t B_t^T sigma0, so the solution is the state the explicit scheme relaxes to. Added nodal
// stiffness (stability only) and per-step forces do not enter.
#include "stratum/continuum/continuum_model.hpp"

#include <vector>

namespace stratum::continuum {

/// Cost figures of one CHOLMOD solve.
struct CholmodStats {
  int n_unknowns = 0;           ///< free DOFs
  long nnz_matrix = 0;          ///< stored entries of the lower triangle of K
  double nnz_factor = 0.0;      ///< entries of L
  double assemble_s = 0.0;      ///< assembly time [s]
  double analyse_s = 0.0;       ///< symbolic analysis (ordering) time [s]
  double factor_s = 0.0;        ///< numeric factorisation time [s]
  double solve_s = 0.0;         ///< forward/back substitution time [s]
  double peak_memory_bytes = 0; ///< CHOLMOD's peak memory use (cholmod_common.memory_usage) [B]
  bool supernodal = false;      ///< CHOLMOD chose the supernodal factorisation
  double relative_residual = 0; ///< ||K u - f|| / ||f|| over the free DOFs
};

struct StaticSolution {
  std::vector<double> displacement; ///< interleaved (ux, uy) per node [m], prescribed DOFs included
  CholmodStats stats;
};

/// Solves K u = f for the model's current boundary conditions and loads; throws std::runtime_error
/// when K is not positive definite (e.g. a rigid-body mode left free: pin or fix some DOFs).
StaticSolution solve_static_cholmod(const ContinuumModel& model);

/// solve_static_cholmod() and ContinuumModel::set_displacement() in one call.
CholmodStats solve_static(ContinuumModel& model);

} // namespace stratum::continuum
