#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include "orient/error.hpp"
#include "orient/tracker.hpp"

namespace orient {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

struct Value {
  int pairs = 0;
  double cost = 0.0;
};

Value value_of(const Eigen::MatrixXd& c, const std::vector<int>& row_to_col) {
  Value v;
  std::vector<int> seen;
  for (std::size_t i = 0; i < row_to_col.size(); ++i) {
    const int j = row_to_col[i];
    if (j < 0) continue;
    EXPECT_TRUE(std::isfinite(c(static_cast<Eigen::Index>(i), j))) << "a forbidden pair was used";
    EXPECT_EQ(std::count(seen.begin(), seen.end(), j), 0) << "column used twice";
    seen.push_back(j);
    ++v.pairs;
    v.cost += c(static_cast<Eigen::Index>(i), j);
  }
  return v;
}

// Every injective assignment of rows to columns (or of columns to rows), allowed pairs only:
// the most pairs, then the least cost.
Value brute_force(const Eigen::MatrixXd& c) {
  const bool t = c.rows() > c.cols();
  const Eigen::MatrixXd a = t ? Eigen::MatrixXd(c.transpose()) : c;
  std::vector<int> cols(static_cast<std::size_t>(a.cols()));
  std::iota(cols.begin(), cols.end(), 0);
  Value best{-1, 0.0};
  do {
    Value v;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (std::isfinite(a(i, cols[i]))) {
        ++v.pairs;
        v.cost += a(i, cols[i]);
      }
    if (v.pairs > best.pairs || (v.pairs == best.pairs && v.cost < best.cost)) best = v;
  } while (std::next_permutation(cols.begin(), cols.end()));
  return best;
}

TEST(SolveAssignment, AClassicThreeByThree) {
  Eigen::MatrixXd c(3, 3);
  c << 4, 1, 3,  //
      2, 0, 5,   //
      3, 2, 2;
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{1, 0, 2}));  // 1 + 2 + 2 = 5
}

TEST(SolveAssignment, RectangularMatricesLeaveTheExtraRowsOrColumnsOut) {
  Eigen::MatrixXd wide(2, 4);
  wide << 9, 9, 1, 9,  //
      9, 2, 9, 9;
  EXPECT_EQ(solve_assignment(wide), (std::vector<int>{2, 1}));
  const std::vector<int> tall = solve_assignment(wide.transpose());
  EXPECT_EQ(tall, (std::vector<int>{-1, 1, 0, -1}));
}

TEST(SolveAssignment, ForbiddenPairsAreNeverUsedAndAllowedOnesAreMaximised) {
  Eigen::MatrixXd c(2, 2);
  // The cheapest single pair (0,0) would block the only way to match both rows.
  c << 0, 100,  //
      1, kInf;
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{1, 0}));
  c << kInf, kInf,  //
      kInf, 3;
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{-1, 1}));
  c.setConstant(kInf);
  EXPECT_EQ(solve_assignment(c), (std::vector<int>{-1, -1}));
}

TEST(SolveAssignment, EmptyMatricesAndBadEntries) {
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 0)).empty());
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd(3, 0)), (std::vector<int>{-1, -1, -1}));
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 4)).empty());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2);
  c(1, 0) = std::nan("");
  EXPECT_THROW(solve_assignment(c), InvalidParams);
  c(1, 0) = -kInf;
  EXPECT_THROW(solve_assignment(c), InvalidParams);
}

TEST(SolveAssignment, EqualsBruteForceOnRandomMatrices) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> cost(-5.0, 20.0), coin(0.0, 1.0);
  std::uniform_int_distribution<int> size(1, 6);
  for (int trial = 0; trial < 400; ++trial) {
    const int rows = size(rng), cols = size(rng);
    const double forbidden_share = trial % 3 == 0 ? 0.0 : 0.35;
    Eigen::MatrixXd c(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        // Some integer costs make ties, where the value must still be optimal.
        const double v = trial % 4 == 1 ? std::round(cost(rng) / 5.0) : cost(rng);
        c(i, j) = coin(rng) < forbidden_share ? kInf : v;
      }
    const std::vector<int> got = solve_assignment(c);
    ASSERT_EQ(got.size(), static_cast<std::size_t>(rows));
    const Value v = value_of(c, got), best = brute_force(c);
    EXPECT_EQ(v.pairs, best.pairs) << "trial " << trial << "\n" << c;
    EXPECT_NEAR(v.cost, best.cost, 1e-9) << "trial " << trial << "\n" << c;
  }
}

}  // namespace
}  // namespace orient
