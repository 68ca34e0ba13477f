// Ngamsom's Theorem 1 surface max eig Z(rho, eta) over a design grid (SPEC §5).
//
// For each rho the CARE  A'P + PA - 2 rho P B B' P + 2I = 0  is solved by
// Newton-Kleinman, warm-started from the previous rho (rho must increase, so
// the previous gain stays stabilising: an LQR gain has infinite upward gain
// margin; an extrapolated start is tried first and kept only if it converges
// to the positive definite solution). Then Z = Z0(rho) + eta Z1(rho) (every
// term is affine in eta) and the largest eigenvalue is tracked along eta: the
// Rayleigh quotient of the extrapolated eigenvector, else Rayleigh-quotient
// iteration steps, each certified by an LDL' factorisation of
// (lambda + delta) I - Z (no eigenvalue above lambda + delta, while a Rayleigh
// quotient never exceeds lambda_max), with a cyclic Jacobi solve as the
// fallback. Nothing here touches Python.
#pragma once

#include <cstddef>
#include <vector>

#include "core.hpp"

namespace scarapid {

struct Uncertain {
  int kind;  // 0: element (row, col) of Delta A; 1: element (row, col) of Delta B
  int row, col;
  double width;  // h_u - h_l (lower bounds are folded into the nominal)
};

struct ZGridProblem {
  double A[36];  // nominal A, row-major 6 x 6
  double B[12];  // nominal B, row-major 6 x 2
  std::vector<Uncertain> elems;
  double sign = -1.0;  // E_j = sign * e_i K_k for a Delta B element; -1 is correct, +1 the paper's
};

enum ZStatus { Z_OK = 0, Z_CARE_FAILED = 1 };

// Newton-Kleinman for one rho from the stabilising warm start P_in (a CARE
// solution at some rho' <= rho). Returns iterations used, or -1 on failure.
int care_newton_kleinman(const double* A, const double* B, double rho, const double* P_in, double* P_out);

// Largest eigenvalue of a symmetric 6 x 6 (row-major) by cyclic Jacobi; v gets its unit eigenvector.
double sym6_max_eig_jacobi(const double* Z, double* v);

// Z0, Z1 (row-major 6 x 6) of Theorem 1 for a CARE solution P at rho.
void theorem1_z01(const ZGridProblem& pb, const double* P, double rho, double* Z0, double* Z1);

// The surface: maxeig (n_rho x n_eta, row-major), P (n_rho x 36), status per rho.
// P0 is a CARE solution at some rho' <= rho[0]. Returns the number of fallbacks to Jacobi.
// Polls ctl (the calling thread checks for signals) and stops early when it is cancelled.
long zgrid(const ZGridProblem& pb, const double* rho, std::size_t n_rho, const double* eta, std::size_t n_eta,
           const double* P0, int n_threads, Control& ctl, double* maxeig, double* P, int* status);

}  // namespace scarapid
