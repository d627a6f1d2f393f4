// The Hungarian algorithm (Kuhn-Munkres with row and column potentials, the shortest augmenting
// path form), for the tracker's detection-to-track assignment.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "orient/error.hpp"
#include "orient/tracker.hpp"

namespace orient {
namespace {

// Rows <= columns: every row gets a column. a is 1-based (row 0 and column 0 unused).
std::vector<int> hungarian(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows()) - 1, m = static_cast<int>(a.cols()) - 1;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double cur = a(i0, j) - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= m; ++j)
    if (p[j] != 0) row_to_col[static_cast<std::size_t>(p[j] - 1)] = j - 1;
  return row_to_col;
}

}  // namespace

std::vector<int> solve_assignment(const Eigen::MatrixXd& cost) {
  const Eigen::Index rows = cost.rows(), cols = cost.cols();
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double c = cost(i, j);
      if (std::isnan(c) || c == -std::numeric_limits<double>::infinity())
        throw InvalidParams("solve_assignment: cost entries must be finite or +infinity");
      if (std::isfinite(c)) {
        lo = std::min(lo, c);
        hi = std::max(hi, c);
      }
    }
  if (!std::isfinite(lo)) return result;  // every pair forbidden

  // A forbidden pair costs more than the allowed costs of any matching can add up to, so that
  // the optimum first has the most allowed pairs, then the least cost among them.
  const bool transpose = rows > cols;
  const Eigen::Index n = std::min(rows, cols), m = std::max(rows, cols);
  const double forbidden = (hi - lo) * static_cast<double>(n + 1) + 1.0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 1, m + 1);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < m; ++j) {
      const double c = transpose ? cost(j, i) : cost(i, j);
      a(i + 1, j + 1) = std::isfinite(c) ? c - lo : forbidden;
    }
  const std::vector<int> match = hungarian(a);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int j = match[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    const Eigen::Index r = transpose ? j : i, c = transpose ? i : j;
    if (std::isfinite(cost(r, c))) result[static_cast<std::size_t>(r)] = static_cast<int>(c);
  }
  return result;
}

}  // namespace orient
