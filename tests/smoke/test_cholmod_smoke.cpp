// ctest-labels: smoke
// CHOLMOD is installed and works: factor and solve a small SPD system (1D Laplacian + identity).
#include <doctest/doctest.h>

#include <cholmod.h>

#include <cmath>
#include <vector>

TEST_CASE("CHOLMOD factors and solves an SPD tridiagonal system") {
  cholmod_common c;
  cholmod_start(&c);
  const int n = 50;
  // Lower triangle only (stype = -1): diagonal 3, sub-diagonal -1.
  cholmod_triplet* t = cholmod_allocate_triplet(n, n, 2 * n, -1, CHOLMOD_REAL, &c);
  auto* ri = static_cast<int*>(t->i);
  auto* ci = static_cast<int*>(t->j);
  auto* vx = static_cast<double*>(t->x);
  std::size_t k = 0;
  for (int i = 0; i < n; ++i) {
    ri[k] = i;
    ci[k] = i;
    vx[k] = 3.0;
    ++k;
    if (i + 1 < n) {
      ri[k] = i + 1;
      ci[k] = i;
      vx[k] = -1.0;
      ++k;
    }
  }
  t->nnz = k;
  cholmod_sparse* a = cholmod_triplet_to_sparse(t, 0, &c);
  cholmod_dense* b = cholmod_ones(n, 1, CHOLMOD_REAL, &c);
  cholmod_factor* l = cholmod_analyze(a, &c);
  REQUIRE(cholmod_factorize(a, l, &c));
  cholmod_dense* x = cholmod_solve(CHOLMOD_A, l, b, &c);
  const auto* xv = static_cast<const double*>(x->x);
  // Residual of A x = 1 row by row; round-off bound for a well-conditioned (cond < 5) system.
  double max_res = 0.0;
  for (int i = 0; i < n; ++i) {
    double r = 3.0 * xv[i] - 1.0;
    if (i > 0)
      r -= xv[i - 1];
    if (i + 1 < n)
      r -= xv[i + 1];
    max_res = std::fmax(max_res, std::fabs(r));
  }
  CHECK(max_res < 1e-12);
  cholmod_free_dense(&x, &c);
  cholmod_free_factor(&l, &c);
  cholmod_free_dense(&b, &c);
  cholmod_free_sparse(&a, &c);
  cholmod_free_triplet(&t, &c);
  cholmod_finish(&c);
}
