// Reader for IMU recordings in the BROAD CSV layout (host only).
//
// Columns are found by name in the header line, so any CSV with the same column names works,
// in any order. Required: t_s, gyr_x, gyr_y, gyr_z (rad/s), acc_x, acc_y, acc_z (m/s^2).
// Optional (needed only for metrics and calibration mode): movement (0/1), theta_x_ref_deg,
// oop_x_deg (deg). Missing values are written "nan".
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace tilt {

struct Recording {
  std::vector<double> t, gyr_x, gyr_y, gyr_z, acc_x, acc_y, acc_z;
  std::vector<double> movement, theta_ref_deg, oop_deg; ///< NaN-filled when the column is absent
  bool has_reference = false;
  std::size_t size() const { return t.size(); }
};

namespace detail {
inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    out.push_back(cell);
  }
  return out;
}
inline double parse_number(const std::string& s) {
  if (s.empty() || s == "nan" || s == "NaN") return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() ? std::numeric_limits<double>::quiet_NaN() : v;
}
} // namespace detail

/// Reads a recording; returns false (with a message in `error`) when the file or a required
/// column is missing.
inline bool read_recording(const std::string& path, Recording& rec, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  if (!std::getline(in, line)) {
    error = "empty file " + path;
    return false;
  }
  const std::vector<std::string> header = detail::split_csv_line(line);
  auto column = [&](const char* name) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  const char* required[] = {"t_s", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z"};
  int idx[7];
  for (int k = 0; k < 7; ++k) {
    idx[k] = column(required[k]);
    if (idx[k] < 0) {
      error = std::string("missing column ") + required[k] + " in " + path;
      return false;
    }
  }
  const int i_mov = column("movement"), i_ref = column("theta_x_ref_deg"), i_oop = column("oop_x_deg");
  rec = Recording{};
  rec.has_reference = i_ref >= 0;
  std::vector<double>* dst[7] = {&rec.t, &rec.gyr_x, &rec.gyr_y, &rec.gyr_z,
                                 &rec.acc_x, &rec.acc_y, &rec.acc_z};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = detail::split_csv_line(line);
    auto get = [&](int i) {
      return (i >= 0 && i < static_cast<int>(cells.size())) ? detail::parse_number(cells[i]) : nan;
    };
    for (int k = 0; k < 7; ++k) dst[k]->push_back(get(idx[k]));
    rec.movement.push_back(get(i_mov));
    rec.theta_ref_deg.push_back(get(i_ref));
    rec.oop_deg.push_back(get(i_oop));
  }
  if (rec.size() < 2) {
    error = "fewer than two samples in " + path;
    return false;
  }
  return true;
}

} // namespace tilt
