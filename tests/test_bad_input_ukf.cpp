// The bad-input matrix (test_bad_input_common.hpp) on the UnscentedKalmanFilter, every scalar:
// the UKF proper (unscented predict through f, which takes dt and must reject dt <= 0) and the
// hybrid filter (the UKF's linear predict, F B Q formed by the caller, with its unscented update).
#include "test_bad_input_common.hpp"

using bad_input::Hybrid;
using bad_input::Ukf;
using microkf::q16_16;
using microkf::q1_31;


MICROKF_BAD_INPUT_CASE("UKF: NaN and Inf in z", nan_inf_in_z, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Hybrid<double>, Hybrid<float>)
MICROKF_BAD_INPUT_CASE("UKF: NaN and Inf in u", nan_inf_in_u, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Hybrid<double>, Hybrid<float>)
MICROKF_BAD_INPUT_CASE("UKF: NaN and Inf in dt", nan_inf_in_dt, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Hybrid<double>, Hybrid<float>)
MICROKF_BAD_INPUT_CASE("UKF: NaN and Inf in Q and R", nan_inf_in_q_and_r, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Hybrid<double>, Hybrid<float>)
MICROKF_BAD_INPUT_CASE("UKF: dt zero or negative", dt_not_positive, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: non-symmetric Q and R", non_symmetric_q_and_r, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: non-symmetric P0", non_symmetric_p0, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: non-positive-definite P0", non_positive_definite_p0, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: non-positive-definite Q", non_positive_definite_q, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: non-positive-definite R", non_positive_definite_r, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: singular innovation covariance", singular_innovation_covariance,
                       "[bad_input][ukf]", Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: outliers without gate", outliers_without_gate, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: outliers with gate", outliers_with_gate, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
MICROKF_BAD_INPUT_CASE("UKF: values beyond the format", overflowing_values, "[bad_input][ukf]",
                       Ukf<double>, Ukf<float>, Ukf<q16_16>, Ukf<q1_31>,
                       Hybrid<double>, Hybrid<float>, Hybrid<q16_16>, Hybrid<q1_31>)
