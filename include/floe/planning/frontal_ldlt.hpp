// A sparse symmetric indefinite LDL^T factorisation by the frontal method,
// for Ipopt's KKT systems of the planners' NLPs, which are long chains of
// small stages (bandwidth ~ 20 whatever the horizon).
//
// Why: MUMPS 5.5 (Debian's Ipopt 3.11) costs ~1e6 instructions of fixed
// overhead per call, about 1 ms per Ipopt iteration on these small systems;
// this solver does the same work in ~1e5.
//
// Method:
//   analyse: reverse Cuthill-McKee ordering of the pattern (small fronts);
//   factor:  rows are assembled into a dense front in that order; a variable
//            is fully summed right after its own row, and the fully summed
//            ones are eliminated with threshold pivoting
//              1x1 pivot d:      |d| >= u max_i |F_ip|
//              2x2 pivot block P: |P^-1| [max_i |F_ip|, max_i |F_ir|]^T <= 1/u
//            (MA27's tests, u = the pivot tolerance); candidates that fail
//            are delayed (stay in the front) and retried after later rows;
//            at the end the remaining front is eliminated with the same
//            tests, the largest pivot forced if none passes.
//   inertia: Sylvester's law on the 1x1 and 2x2 blocks of D.
// The factors live in caller-provided arrays (MA27's convention), so the
// solver can stand in for MA27 behind Ipopt's HSL loader (LSL_setMA27):
// register_frontal_ldlt_as_ma27() does that, then Ipopt's `linear_solver
// ma27` uses this code.
#pragma once

#include <vector>

namespace floe::planning {

class FrontalLdlt {
 public:
  enum class Status { Ok, Singular, NeedMoreReal, NeedMoreInt };

  // Pattern of a symmetric n x n matrix: nnz 0-based (row, col) entries of
  // either triangle; duplicates are summed. Writes the elimination order to
  // `order` (n entries) and estimates of the factor storage.
  static void analyse(int n, int nnz, const int* rows, const int* cols, int* order, long& real_estimate,
                      long& int_estimate);

  // Factors values[0..nnz) (same pattern) into a[0..la), iw[0..liw).
  // On NeedMore*, `required` is the size needed. `rank_deficiency` counts
  // forced (tiny) pivots when Singular.
  static Status factor(int n, int nnz, const int* rows, const int* cols, const double* values, const int* order,
                       double pivot_tolerance, double* a, long la, int* iw, long liw, int& negative_eigenvalues,
                       long& required);

  // Solves A x = b in place with the factors.
  static void solve(const double* a, const int* iw, double* rhs);
};

// Installs FrontalLdlt as Ipopt's MA27 (once per process; thread-safe).
void register_frontal_ldlt_as_ma27();

}  // namespace floe::planning
