// The IEEE-type kernels of the KF (float and double take them: detail::vectorised_products_v)
// counted on Counted<double> by switching that trait on for it in this executable only:
// full covariance products mirrored, in the batch, sequential and predict paths. The finiteness
// reductions of the IEEE path (sum(v * 0), selected by std::is_floating_point) cannot be taken
// by a wrapper; they are subtracted from the formula (complexity::Ops checks).
#include <microkf/detail/scalar_ops.hpp>
#include <microkf/scalar/counted.hpp>

namespace microkf {
namespace detail {
template <>
inline constexpr bool vectorised_products_v<Counted<double>> = true;
} // namespace detail
} // namespace microkf

#include "test_complexity_sweep.hpp"

#include <microkf/kalman_filter.hpp>

namespace {
using namespace complexity_test;

cx::Ops without_checks(const cx::PredictCost& c) { return c.total() + (-1) * c.checks; }
cx::Ops without_checks(const cx::UpdateCost& c) { return c.total() + (-1) * c.checks; }

struct IeeeKernelCounts {
  template <int N, int M, int P>
  void run() {
    Lcg g(static_cast<std::uint32_t>(5000 + 1000 * N + 100 * M + P));
    using Filter = microkf::KalmanFilter<C, N, M, P>;
    const Eigen::Matrix<C, N, 1> x0 = random_matrix<N, 1>(g);
    const Eigen::Matrix<C, N, N> P0 = random_spd<N>(g, 1.0, 0.5);
    Eigen::Matrix<C, N, N> F = random_matrix<N, N>(g, 0.2);
    for (int i = 0; i < N; ++i) F(i, i) = F(i, i) + C(1.0);
    const Eigen::Matrix<C, N, P> B = random_matrix<N, P>(g);
    const Eigen::Matrix<C, P, 1> u = random_matrix<P, 1>(g);
    const Eigen::Matrix<C, N, N> Q = random_spd<N>(g, 0.01, 0.01);
    const Eigen::Matrix<C, M, N> H = random_matrix<M, N>(g);
    const Eigen::Matrix<C, M, M> R_dense = random_spd<M>(g, 0.5, 0.2);
    const Eigen::Matrix<C, M, M> R_diag = random_diagonal<M>(g, 0.2, 1.0);
    const Eigen::Matrix<C, M, 1> z = random_matrix<M, 1>(g);
    {
      Filter kf(x0, P0);
      microkf::CountingScope scope;
      require_ok(kf.predict(F, B, u, Q), describe("step status", N, M, P));
      require_counts(scope.counts(), without_checks(cx::kf_predict(N, P, cx::Arithmetic::ieee)),
                     describe("KF predict, IEEE kernels", N, M, P));
    }
    const cx::UpdateForm forms[] = {cx::UpdateForm::joseph, cx::UpdateForm::short_form,
                                    cx::UpdateForm::sequential_joseph,
                                    cx::UpdateForm::sequential_short};
    for (const auto form : forms) {
      microkf::FilterOptions o;
      const bool sequential = form == cx::UpdateForm::sequential_joseph ||
                              form == cx::UpdateForm::sequential_short;
      const bool joseph = form == cx::UpdateForm::joseph || form == cx::UpdateForm::sequential_joseph;
      o.covariance_form = joseph ? microkf::CovarianceForm::joseph : microkf::CovarianceForm::short_form;
      o.sequential_update = sequential;
      Filter kf(x0, P0, o);
      microkf::CountingScope scope;
      require_ok(kf.template update<M>(H, sequential ? R_diag : R_dense, z).status,
                 describe("step status", N, M, P));
      require_counts(scope.counts(),
                     without_checks(cx::kf_update(N, M, form, cx::Arithmetic::ieee)),
                     describe(sequential ? "KF sequential update, IEEE kernels"
                                         : "KF batch update, IEEE kernels", N, M, P) +
                         (joseph ? " (Joseph)" : " (short form)"));
    }
    ++points;
  }
  int points = 0;
};
} // namespace

// 48 of the sweep points (n = 1..6 and n = 12..16, every corner): the IEEE kernels
// are a second evaluation of the same steps, checked here for their shape.
TEST_CASE("KalmanFilter IEEE-type kernels count as complexity::Arithmetic::ieee says",
          "[complexity][kf][ieee]") {
  IeeeKernelCounts t;
  for_points<0, 24>(t);
  for_points<47, 71>(t);
  CHECK(t.points == 48);
}
