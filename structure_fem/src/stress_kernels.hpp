// Inline stress evaluations shared by the Material classes and the element loops, so that the
// hot loop of the explicit step calls them without a virtual call per Gauss point.
// (Private to structure_fem/src.)
#pragma once

namespace fsi::fem::kernels {

/// Small strain: P = sigma = lambda tr(H) I + mu (H + H^T).
struct LinearStress {
  double lambda, mu;
  inline void operator()(const double* H, double* P) const {
    const double tr = lambda * (H[0] + H[4] + H[8]);
    P[0] = 2 * mu * H[0] + tr;
    P[4] = 2 * mu * H[4] + tr;
    P[8] = 2 * mu * H[8] + tr;
    P[1] = P[3] = mu * (H[1] + H[3]);
    P[2] = P[6] = mu * (H[2] + H[6]);
    P[5] = P[7] = mu * (H[5] + H[7]);
  }
};

/// St. Venant-Kirchhoff: E = (H + H^T + H^T H)/2, S = lambda tr(E) I + 2 mu E, P = (I + H) S.
struct SvkStress {
  double lambda, mu;
  inline void operator()(const double* H, double* P) const {
    double E[6];  // xx yy zz xy xz yz
    E[0] = H[0] + 0.5 * (H[0] * H[0] + H[3] * H[3] + H[6] * H[6]);
    E[1] = H[4] + 0.5 * (H[1] * H[1] + H[4] * H[4] + H[7] * H[7]);
    E[2] = H[8] + 0.5 * (H[2] * H[2] + H[5] * H[5] + H[8] * H[8]);
    E[3] = 0.5 * (H[1] + H[3] + H[0] * H[1] + H[3] * H[4] + H[6] * H[7]);
    E[4] = 0.5 * (H[2] + H[6] + H[0] * H[2] + H[3] * H[5] + H[6] * H[8]);
    E[5] = 0.5 * (H[5] + H[7] + H[1] * H[2] + H[4] * H[5] + H[7] * H[8]);
    const double tr = lambda * (E[0] + E[1] + E[2]);
    const double S[9] = {2 * mu * E[0] + tr, 2 * mu * E[3],      2 * mu * E[4],
                         2 * mu * E[3],      2 * mu * E[1] + tr, 2 * mu * E[5],
                         2 * mu * E[4],      2 * mu * E[5],      2 * mu * E[2] + tr};
    for (int i = 0; i < 3; ++i)
      for (int J = 0; J < 3; ++J)
        P[3 * i + J] =
            S[3 * i + J] + H[3 * i] * S[J] + H[3 * i + 1] * S[3 + J] + H[3 * i + 2] * S[6 + J];
  }
};

}  // namespace fsi::fem::kernels
