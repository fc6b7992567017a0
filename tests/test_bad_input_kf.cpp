// The bad-input matrix (test_bad_input_common.hpp) on the KalmanFilter, every scalar.
// The linear predict takes no dt: a NaN dt reaches it inside F, B and Q, and dt <= 0 is the
// caller's business (F(-dt) is a valid transition backwards in time).
#include "test_bad_input_common.hpp"

using bad_input::Kf;
using microkf::q16_16;
using microkf::q1_31;

MICROKF_BAD_INPUT_CASE("KF: NaN and Inf in z", nan_inf_in_z, "[bad_input][kf]", Kf<double>, Kf<float>)
MICROKF_BAD_INPUT_CASE("KF: NaN and Inf in u", nan_inf_in_u, "[bad_input][kf]", Kf<double>, Kf<float>)
MICROKF_BAD_INPUT_CASE("KF: NaN and Inf in dt", nan_inf_in_dt, "[bad_input][kf]", Kf<double>, Kf<float>)
MICROKF_BAD_INPUT_CASE("KF: NaN and Inf in Q and R", nan_inf_in_q_and_r, "[bad_input][kf]", Kf<double>, Kf<float>)
MICROKF_BAD_INPUT_CASE("KF: non-symmetric Q and R", non_symmetric_q_and_r, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: non-symmetric P0", non_symmetric_p0, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: non-positive-definite P0", non_positive_definite_p0, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: non-positive-definite Q", non_positive_definite_q, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: non-positive-definite R", non_positive_definite_r, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: singular innovation covariance", singular_innovation_covariance,
                       "[bad_input][kf]", Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: outliers without gate", outliers_without_gate, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: outliers with gate", outliers_with_gate, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
MICROKF_BAD_INPUT_CASE("KF: values beyond the format", overflowing_values, "[bad_input][kf]",
                       Kf<double>, Kf<float>, Kf<q16_16>, Kf<q1_31>)
