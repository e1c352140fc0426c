#include "stratum/continuum/static_solve.hpp"

#include <cholmod.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace stratum::continuum {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// RAII owner of a cholmod_common and the objects created with it.
struct Cholmod {
  cholmod_common c{};
  Cholmod() { cholmod_start(&c); }
  ~Cholmod() { cholmod_finish(&c); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

} // namespace

StaticSolution solve_static_cholmod(const ContinuumModel& model) {
  const auto t_asm = std::chrono::steady_clock::now();
  const Grid& g = model.grid();
  const int nn = g.n_nodes();
  // Free-DOF numbering in node order.
  std::vector<int> dof_index(2 * nn, -1);
  int n_free = 0;
  for (int n = 0; n < nn; ++n) {
    for (int d = 0; d < 2; ++d) {
      if (!model.is_fixed(n, d))
        dof_index[2 * n + d] = n_free++;
    }
  }
  StaticSolution out;
  out.displacement.assign(2 * nn, 0.0);
  for (int n = 0; n < nn; ++n) {
    for (int d = 0; d < 2; ++d) {
      if (model.is_fixed(n, d))
        out.displacement[2 * n + d] = model.prescribed_displacement(n, d);
    }
  }
  out.stats.n_unknowns = n_free;
  if (n_free == 0) {
    return out;
  }
  // Node adjacency through zones, sorted: the sparsity pattern.
  std::vector<std::vector<int>> adj(nn);
  for (const auto& z : g.zones) {
    for (int a : z) {
      for (int b : z)
        adj[a].push_back(b);
    }
  }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  // Column pointers of the lower triangle (rows >= column) over free DOFs.
  std::vector<long> col_ptr(n_free + 1, 0);
  std::vector<int> rows;
  for (int n = 0; n < nn; ++n) {
    for (int d = 0; d < 2; ++d) {
      const int col = dof_index[2 * n + d];
      if (col < 0)
        continue;
      for (int m : adj[n]) {
        for (int e = 0; e < 2; ++e) {
          const int row = dof_index[2 * m + e];
          if (row >= col)
            rows.push_back(row);
        }
      }
      col_ptr[col + 1] = static_cast<long>(rows.size());
    }
  }
  std::vector<double> vals(rows.size(), 0.0);
  std::vector<double> rhs(n_free, 0.0);
  const auto f_in_situ = model.in_situ_forces();
  for (int n = 0; n < nn; ++n) {
    for (int d = 0; d < 2; ++d) {
      const int i = dof_index[2 * n + d];
      if (i >= 0)
        rhs[i] = model.persistent_force(n, d) + f_in_situ[2 * n + d];
    }
  }
  for (int z = 0; z < g.n_zones(); ++z) {
    const auto k = model.zone_stiffness(z);
    const auto& c = g.zones[z];
    for (int a = 0; a < 8; ++a) {
      const int row = dof_index[2 * c[a / 2] + a % 2];
      if (row < 0)
        continue;
      for (int b = 0; b < 8; ++b) {
        const int gb = 2 * c[b / 2] + b % 2;
        const int col = dof_index[gb];
        const double kab = k[8 * a + b];
        if (col < 0) {
          rhs[row] -= kab * out.displacement[gb]; // prescribed DOF to the right-hand side
        } else if (row >= col) {
          const auto first = rows.begin() + col_ptr[col];
          const auto last = rows.begin() + col_ptr[col + 1];
          const auto it = std::lower_bound(first, last, row);
          vals[it - rows.begin()] += kab;
        }
      }
    }
  }
  out.stats.nnz_matrix = static_cast<long>(rows.size());
  out.stats.assemble_s = seconds_since(t_asm);

  Cholmod cm;
  cholmod_sparse* a =
      cholmod_allocate_sparse(n_free, n_free, rows.size(), 1, 1, -1, CHOLMOD_REAL, &cm.c);
  if (a == nullptr)
    throw std::runtime_error("CHOLMOD: out of memory allocating K");
  auto* ap = static_cast<int*>(a->p);
  auto* ai = static_cast<int*>(a->i);
  auto* ax = static_cast<double*>(a->x);
  for (int j = 0; j <= n_free; ++j)
    ap[j] = static_cast<int>(col_ptr[j]);
  std::copy(rows.begin(), rows.end(), ai);
  std::copy(vals.begin(), vals.end(), ax);
  cholmod_dense* b = cholmod_allocate_dense(n_free, 1, n_free, CHOLMOD_REAL, &cm.c);
  std::copy(rhs.begin(), rhs.end(), static_cast<double*>(b->x));

  auto t0 = std::chrono::steady_clock::now();
  cholmod_factor* l = cholmod_analyze(a, &cm.c);
  out.stats.analyse_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  const int ok = cholmod_factorize(a, l, &cm.c);
  out.stats.factor_s = seconds_since(t0);
  if (!ok || cm.c.status == CHOLMOD_NOT_POSDEF) {
    const long minor = static_cast<long>(l->minor);
    cholmod_free_factor(&l, &cm.c);
    cholmod_free_dense(&b, &cm.c);
    cholmod_free_sparse(&a, &cm.c);
    throw std::runtime_error(
        "static solve: the stiffness matrix is not positive definite (CHOLMOD failed at column " +
        std::to_string(minor) +
        "); a rigid-body mode is probably unrestrained: fix or pin some DOFs");
  }
  out.stats.supernodal = l->is_super != 0;
  out.stats.nnz_factor = cm.c.lnz;
  t0 = std::chrono::steady_clock::now();
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, l, b, &cm.c);
  out.stats.solve_s = seconds_since(t0);
  out.stats.peak_memory_bytes = static_cast<double>(cm.c.memory_usage);
  const auto* xv = static_cast<const double*>(x->x);
  // Residual K x - b from our own lower-triangle CSC (keeps clear of CHOLMOD's GPL MatrixOps).
  {
    std::vector<double> kx(n_free, 0.0);
    for (int j = 0; j < n_free; ++j) {
      for (long p = col_ptr[j]; p < col_ptr[j + 1]; ++p) {
        const int i = rows[p];
        kx[i] += vals[p] * xv[j];
        if (i != j)
          kx[j] += vals[p] * xv[i];
      }
    }
    double rn = 0.0, bn = 0.0;
    for (int i = 0; i < n_free; ++i) {
      rn += (kx[i] - rhs[i]) * (kx[i] - rhs[i]);
      bn += rhs[i] * rhs[i];
    }
    out.stats.relative_residual = bn > 0.0 ? std::sqrt(rn / bn) : std::sqrt(rn);
  }
  for (int n = 0; n < nn; ++n) {
    for (int d = 0; d < 2; ++d) {
      const int i = dof_index[2 * n + d];
      if (i >= 0)
        out.displacement[2 * n + d] = xv[i];
    }
  }
  cholmod_free_dense(&x, &cm.c);
  cholmod_free_factor(&l, &cm.c);
  cholmod_free_dense(&b, &cm.c);
  cholmod_free_sparse(&a, &cm.c);
  return out;
}

CholmodStats solve_static(ContinuumModel& model) {
  auto sol = solve_static_cholmod(model);
  model.set_displacement(sol.displacement);
  return sol.stats;
}

} // namespace stratum::continuum
