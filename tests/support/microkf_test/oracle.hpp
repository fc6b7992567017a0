// Loader for the FilterPy reference vectors in tests/data (schema_version 1; see
// tests/data/README.md) and the comparison helpers the filter tests share.
#pragma once

#include <microkf_test/json.hpp>

#include <microkf/scalar/traits.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace microkf_test {

inline std::string data_path(const std::string& file) {
  return std::string(MICROKF_TEST_DATA_DIR) + "/" + file;
}

/// A JSON vector (flat array) as a column, or a matrix (array of rows) row-major.
inline Eigen::MatrixXd to_matrix(const json::Value& v) {
  if (!v.is_array()) throw std::runtime_error("oracle: expected an array");
  if (v.size() == 0) return Eigen::MatrixXd(0, 0);
  if (!v[0].is_array()) {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(v.size()), 1);
    for (std::size_t i = 0; i < v.size(); ++i) m(static_cast<Eigen::Index>(i), 0) = v[i].number();
    return m;
  }
  const std::size_t rows = v.size(), cols = v[0].size();
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t i = 0; i < rows; ++i) {
    if (v[i].size() != cols) throw std::runtime_error("oracle: ragged matrix");
    for (std::size_t j = 0; j < cols; ++j) {
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[i][j].number();
    }
  }
  return m;
}

inline std::optional<Eigen::MatrixXd> optional_matrix(const json::Value& obj, const std::string& key) {
  if (!obj.has(key) || obj[key].is_null()) return std::nullopt;
  return to_matrix(obj[key]);
}

struct OracleStep {
  int k = 0;
  double t = 0.0, dt = 0.0;
  std::optional<Eigen::MatrixXd> u, z, R_override;  // z empty: update(None)
  Eigen::MatrixXd x_prior, P_prior, x_post, P_post, y, S, K;
  double log_likelihood = 0.0, nis = 0.0;
  std::optional<double> log_likelihood_plain;
  const json::Value* raw = nullptr;  // every key of the step (sigma points, notes, ...)
};

struct OracleCase {
  std::string name;
  int n = 0, m = 0, p = 0;
  std::optional<Eigen::MatrixXd> F, B, H;
  Eigen::MatrixXd Q, R, x0, P0;
  std::vector<OracleStep> steps;
  /// tolerance_hint.rel per array (x_prior, P_prior, x_post, P_post); absent keys stay 0.
  double rel_x_prior = 0, rel_P_prior = 0, rel_x_post = 0, rel_P_post = 0;
  json::Value doc;  // the whole file (model text, sigma points, summary, crosscheck, ...)
};

inline OracleCase load_oracle(const std::string& file) {
  OracleCase c;
  c.doc = json::parse_file(data_path(file));
  const json::Value& d = c.doc;
  if (d["schema_version"].number() != 1.0) throw std::runtime_error("oracle: schema_version");
  c.name = d["case"].string();
  c.n = static_cast<int>(d["dims"]["n"].number());
  c.m = static_cast<int>(d["dims"]["m"].number());
  c.p = static_cast<int>(d["dims"]["p"].number());
  const json::Value& model = d["model"];
  c.F = optional_matrix(model, "F");
  c.B = optional_matrix(model, "B");
  c.H = optional_matrix(model, "H");
  c.Q = to_matrix(d["Q"]);
  c.R = to_matrix(d["R"]);
  c.x0 = to_matrix(d["x0"]);
  c.P0 = to_matrix(d["P0"]);
  const json::Value& rel = d["tolerance_hint"]["rel"];
  auto rel_of = [&](const char* key) { return rel.has(key) ? rel[key].number() : 0.0; };
  c.rel_x_prior = rel_of("x_prior");
  c.rel_P_prior = rel_of("P_prior");
  c.rel_x_post = rel_of("x_post");
  c.rel_P_post = rel_of("P_post");
  const json::Value& steps = d["steps"];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const json::Value& s = steps[i];
    OracleStep st;
    st.raw = &s;
    st.k = static_cast<int>(s["k"].number());
    st.t = s["t"].number();
    st.dt = s["dt"].number();
    st.u = optional_matrix(s, "u");
    st.z = optional_matrix(s, "z");
    st.R_override = optional_matrix(s, "R_override");
    st.x_prior = to_matrix(s["x_prior"]);
    st.P_prior = to_matrix(s["P_prior"]);
    st.x_post = to_matrix(s["x_post"]);
    st.P_post = to_matrix(s["P_post"]);
    if (s.has("y")) st.y = to_matrix(s["y"]);
    if (s.has("S")) st.S = to_matrix(s["S"]);
    if (s.has("K")) st.K = to_matrix(s["K"]);
    if (s.has("log_likelihood")) st.log_likelihood = s["log_likelihood"].number();
    if (s.has("nis")) st.nis = s["nis"].number();
    if (s.has("log_likelihood_plain") && !s["log_likelihood_plain"].is_null()) {
      st.log_likelihood_plain = s["log_likelihood_plain"].number();
    }
    c.steps.push_back(std::move(st));
  }
  return c;
}

/// A double matrix converted to a fixed-size matrix of scalar T, after multiplying by scale.
template <class T, int R, int C>
Eigen::Matrix<T, R, C> to_scalar(const Eigen::MatrixXd& m, double scale = 1.0) {
  if (m.rows() != R || m.cols() != C) throw std::runtime_error("oracle: size mismatch");
  Eigen::Matrix<T, R, C> out;
  for (Eigen::Index i = 0; i < R; ++i) {
    for (Eigen::Index j = 0; j < C; ++j) out(i, j) = T(m(i, j) * scale);
  }
  return out;
}

/// Any microkf-scalar matrix as double, divided by scale.
template <class Derived>
Eigen::MatrixXd to_double(const Eigen::MatrixBase<Derived>& m, double scale = 1.0) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = microkf::to_double(m.coeff(i, j)) / scale;
  }
  return out;
}

// Plain loops: GCC 12's -Warray-bounds misfires on Eigen's vectorised reductions of 1 x 1
// dynamic matrices.
inline double max_abs(const Eigen::MatrixXd& a) {
  double m = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) m = std::max(m, std::fabs(a(i, j)));
  }
  return m;
}

/// max |a - b| over all coefficients; NaN anywhere gives NaN, a size mismatch infinity.
inline double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return INFINITY;
  double m = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double d = std::fabs(a(i, j) - b(i, j));
      if (!(d <= m)) m = d;
    }
  }
  return m;
}

/// Norm-wise relative deviation max|A - B| / scale, the README's tolerance rule with
/// scale = max|B| (or the scale of z for y, S and K).
inline double relative_deviation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double scale) {
  return max_abs_diff(a, b) / scale;
}

/// Tracks the worst relative deviation of one quantity over a run, for the test's report.
struct WorstDeviation {
  double value = 0.0;
  int step = 0;
  void add(double v, int k) {
    if (!(v <= value)) {  // also records NaN
      value = v;
      step = k;
    }
  }
};

} // namespace microkf_test
