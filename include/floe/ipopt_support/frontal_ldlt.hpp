// A sparse symmetric indefinite LDL^T factorisation by the frontal method,
// for Ipopt's KKT systems of the planners' NLPs, which are long chains of
// small stages (bandwidth ~ 20 whatever the horizon).
//
// Why: MUMPS 5.5 (Debian's Ipopt 3.11) costs ~1e6 instructions of fixed
// overhead per call, about 1 ms per Ipopt iteration on these small systems;
// this solver factors the LTP's KKT matrix (n = 320, fronts ~8) in ~1.6e5
// instructions and solves with it in ~5e4.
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
// Implementation: the front keeps both triangles and updates each entry by
// itself (F_ij -= (F_ip / d) F_jp, so the two triangles round apart) in the
// order of the plain elimination, so the factors and solutions are bit for
// bit those of a straightforward implementation. An eliminated slot is
// refilled by the front's last one (column pointers swapped, one row
// moved); the rank-1/2 updates run on the columns with GCC vectors, unrolled
// for each front size up to 16, and in an AVX clone picked at load time on
// CPUs that have it (mul/sub only, no fused multiply-add: the same bits as
// the SSE2 path). The row lists of the assembly are cached per thread and
// rebuilt only when (n, pattern, order) differ from the previous call's;
// the front storage is per thread too, and nothing else carries over.
// The factors live in caller-provided arrays (MA27's convention, in a private
// format), so the solver can stand in for MA27 behind Ipopt's HSL loader
// (LSL_setMA27): register_frontal_ldlt_as_ma27() does that, then Ipopt's
// `linear_solver ma27` uses this code.
#pragma once

#include <vector>

namespace floe::ipopt_support {

class FrontalLdlt {
 public:
  enum class Status { Ok, Singular, NeedMoreReal, NeedMoreInt };

  // Pattern of a symmetric n x n matrix: nnz 0-based (row, col) entries of
  // either triangle; duplicates are summed. Writes the elimination order to
  // `order` (n entries) and estimates of the factor storage.
  static void analyse(int n, int nnz, const int* rows, const int* cols, int* order, long& real_estimate,
                      long& int_estimate);

  // Factors values[0..nnz) (same pattern) into a[0..la), iw[0..liw).
  // On NeedMore*, `required` is the size needed. Singular: a pivot had to be
  // forced (no candidate passed the tests and the largest was ~0).
  static Status factor(int n, int nnz, const int* rows, const int* cols, const double* values, const int* order,
                       double pivot_tolerance, double* a, long la, int* iw, long liw, int& negative_eigenvalues,
                       long& required);

  // Solves A x = b in place with the factors.
  static void solve(const double* a, const int* iw, double* rhs);
};

// Installs FrontalLdlt as Ipopt's MA27 (once per process; thread-safe).
void register_frontal_ldlt_as_ma27();

}  // namespace floe::ipopt_support
