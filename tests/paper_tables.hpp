#pragma once
// Tables 1-3 of Zhao, Feng, Wang & Wang (2018), typed in again from the paper independently of
// the engine's copy, and the polynomials they define (eqs. 38, 41, 42).
#include <cmath>

namespace sdem::test {

struct PaperRow {
  double mu, b1_1, b2_1, b3_1, b0_2, b1_2, b2_2, b0_3, b1_3, b2_3, b3_3, b4_3;
};
inline const PaperRow kPaper[] = {
    {1, 0.6187, -0.0694, 0.0513, 0.3011, 0.7960, 0.5082, 0.3011, 0.4385, 0.2431, 0.0604, 0.0057},
    {2, 0.9078, -0.0220, 0.0593, 0.4989, 0.9877, 0.4630, 0.4989, 0.6638, 0.3227, 0.0665, 0.0047},
    {4, 1.2343, 0.0938, 0.0481, 0.7672, 1.2044, 0.4090, 0.7672, 0.8981, 0.3460, 0.0408, -0.0010},
    {10, 1.6938, 0.3399, 0.0085, 1.2141, 1.4986, 0.3339, 1.2141, 1.1507, 0.2440, -0.0498, -0.0161},
    {20, 2.0466, 0.5777, -0.0344, 1.6022, 1.7139, 0.2781, 1.6022, 1.2872, 0.1058, -0.1316, -0.0277},
    {35, 2.3291, 0.7919, -0.0745, 1.9357, 1.8810, 0.2342, 1.9357, 1.3770, 0.0012, -0.1810, -0.0333},
    {50, 2.5069, 0.9361, -0.1018, 2.1544, 1.9845, 0.2066, 2.1544, 1.4295, -0.0516, -0.1999, -0.0345},
};

inline double paper_p11(const PaperRow& r, double a) { return 1.0 + r.b1_1 * a + r.b2_1 * a * a + r.b3_1 * a * a * a; }
inline double paper_p12(const PaperRow& r, double a) { return r.b0_2 + r.b1_2 * a + r.b2_2 * a * a; }
inline double paper_p13(const PaperRow& r, double a) {
  return r.b0_3 + r.b1_3 * a + r.b2_3 * a * a + r.b3_3 * a * a * a + r.b4_3 * a * a * a * a;
}

/// The printed coefficients carry four decimals: each polynomial value at x is known to within
/// half a unit of the last digit times sum_k |x|^k (k = 0 for case I's exact b0 = 1 excluded).
inline double paper_rounding(double x, int degree, bool exact_b0 = false) {
  double sum = 0.0, p = 1.0;
  for (int k = 0; k <= degree; ++k, p *= std::abs(x))
    if (k > 0 || !exact_b0) sum += p;
  return 0.5e-4 * sum;
}

}  // namespace sdem::test
