// The bad-input matrix (test_bad_input_common.hpp) on the ExtendedKalmanFilter (model-based steps), every scalar.
// The model-based predict takes dt and must reject dt <= 0.
#include "test_bad_input_common.hpp"

using bad_input::Ekf;
using microkf::q16_16;
using microkf::q1_31;

MICROKF_BAD_INPUT_CASE("EKF: NaN and Inf in z", nan_inf_in_z, "[bad_input][ekf]", Ekf<double>, Ekf<float>)
MICROKF_BAD_INPUT_CASE("EKF: NaN and Inf in u", nan_inf_in_u, "[bad_input][ekf]", Ekf<double>, Ekf<float>)
MICROKF_BAD_INPUT_CASE("EKF: NaN and Inf in dt", nan_inf_in_dt, "[bad_input][ekf]", Ekf<double>, Ekf<float>)
MICROKF_BAD_INPUT_CASE("EKF: NaN and Inf in Q and R", nan_inf_in_q_and_r, "[bad_input][ekf]", Ekf<double>, Ekf<float>)
MICROKF_BAD_INPUT_CASE("EKF: non-symmetric Q and R", non_symmetric_q_and_r, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: non-symmetric P0", non_symmetric_p0, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: non-positive-definite P0", non_positive_definite_p0, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: non-positive-definite Q", non_positive_definite_q, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: non-positive-definite R", non_positive_definite_r, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: singular innovation covariance", singular_innovation_covariance,
                       "[bad_input][ekf]", Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: outliers without gate", outliers_without_gate, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: outliers with gate", outliers_with_gate, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: values beyond the format", overflowing_values, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
MICROKF_BAD_INPUT_CASE("EKF: dt zero or negative", dt_not_positive, "[bad_input][ekf]",
                       Ekf<double>, Ekf<float>, Ekf<q16_16>, Ekf<q1_31>)
