// complexity_benchmark: exact operation counts of every microkf filter step, turned into a
// predicted time per step and CPU load on the paper's microcontrollers.
//
// Default run: the paper's tilt case (n=2 states, m=2 measurements, p=1 input at 26 Hz) for every
// filter, its sub-step breakdown, a sweep over n, and the largest n each MCU can run within a CPU
// budget. Writes complexity.csv, largest_n.csv and (with python3 + matplotlib) complexity.png.
//
// The counts come from microkf/complexity.hpp (checked equal to Counted<double> by the tests);
// the costs from microkf/mcu.hpp.

#include "microkf/complexity.hpp"
#include "microkf/mcu.hpp"

#include "closed_loop.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace {

namespace cx = microkf::complexity;
namespace mcu = microkf::mcu;

struct Options {
  std::vector<cx::Filter> filters{std::begin(cx::all_filters), std::end(cx::all_filters)};
  int n = 2, m = 2, p = 1;  // the paper's tilt case
  double rate_hz = 26.0;
  std::string mcu_filter = "all";
  std::vector<mcu::Format> formats{mcu::Format::float32, mcu::Format::q16_16};
  double budget = 0.10;
  int sweep_max = 32;
  std::string output = "out/complexity";
  std::string measured;  // steps.json of the emulated M0+ benchmark; default beside the output
  bool plot = true;
};

void usage(std::FILE* to) {
  std::fprintf(to,
               "usage: complexity_benchmark [options]\n"
               "  --filter NAME[,NAME]  kf, kf_short, kf_sequential, steady_state, ekf, ukf, hybrid,\n"
               "                        or all (default)\n"
               "  --n N --m M --p P     the point of the first table (default 2 2 1: the tilt case)\n"
               "  --rate HZ             step rate for the CPU load (default 26)\n"
               "  --mcu NAME            profiles whose MCU name contains NAME (ATmega328, STM32L053,\n"
               "                        STM32F4x, FPU, ...), or all (default)\n"
               "  --scalar F[,F]        float, double, q16_16, q1_31, or all (default float,q16_16)\n"
               "  --budget FRACTION     CPU budget for the largest-n search (default 0.10 = 10 %%)\n"
               "  --sweep-max N         largest n of the sweep (default 32)\n"
               "  --output DIR          where CSV and PNG go (default out/complexity)\n"
               "  --measured FILE       steps.json of the emulated Cortex-M0+ benchmark for the\n"
               "                        closed loop (default: DIR/../cortex_m0/steps.json)\n"
               "  --no-plot             do not run the plot script\n");
}

bool lower_contains(const std::string& hay, const std::string& needle) {
  std::string a = hay, b = needle;
  for (auto& c : a) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (auto& c : b) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return a.find(b) != std::string::npos;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    const std::size_t end = comma == std::string::npos ? s.size() : comma;
    if (end > start) out.push_back(s.substr(start, end - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parse_int(const char* text, int lo, int hi, int& out) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_double(const char* text, double lo, double hi, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !(v >= lo && v <= hi)) return false;
  out = v;
  return true;
}

bool parse_filters(const std::string& text, std::vector<cx::Filter>& out) {
  if (text == "all") {
    out.assign(std::begin(cx::all_filters), std::end(cx::all_filters));
    return true;
  }
  out.clear();
  for (const auto& name : split(text)) {
    bool found = false;
    for (auto f : cx::all_filters) {
      if (name == cx::to_string(f)) {
        out.push_back(f);
        found = true;
      }
    }
    if (!found) return false;
  }
  return !out.empty();
}

bool parse_formats(const std::string& text, std::vector<mcu::Format>& out) {
  const mcu::Format all[] = {mcu::Format::float32, mcu::Format::float64, mcu::Format::q16_16,
                             mcu::Format::q1_31};
  if (text == "all") {
    out.assign(std::begin(all), std::end(all));
    return true;
  }
  out.clear();
  for (const auto& name : split(text)) {
    bool found = false;
    for (auto f : all) {
      if (name == mcu::to_string(f) || (name == "float32" && f == mcu::Format::float32) ||
          (name == "float64" && f == mcu::Format::float64)) {
        out.push_back(f);
        found = true;
      }
    }
    if (!found) return false;
  }
  return !out.empty();
}

bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    const char* v = has_value ? argv[i + 1] : "";
    bool ok = true;
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (a == "--no-plot") {
      o.plot = false;
      continue;
    } else if (!has_value) {
      std::fprintf(stderr, "complexity_benchmark: %s needs a value\n", a.c_str());
      return false;
    } else if (a == "--filter") {
      ok = parse_filters(v, o.filters);
    } else if (a == "--n") {
      ok = parse_int(v, 1, 4096, o.n);
    } else if (a == "--m") {
      ok = parse_int(v, 1, 4096, o.m);
    } else if (a == "--p") {
      ok = parse_int(v, 0, 4096, o.p);
    } else if (a == "--rate") {
      ok = parse_double(v, 1e-6, 1e9, o.rate_hz);
    } else if (a == "--mcu") {
      o.mcu_filter = v;
    } else if (a == "--scalar") {
      ok = parse_formats(v, o.formats);
    } else if (a == "--budget") {
      ok = parse_double(v, 1e-9, 1.0, o.budget);
    } else if (a == "--sweep-max") {
      ok = parse_int(v, 1, 4096, o.sweep_max);
    } else if (a == "--output") {
      o.output = v;
    } else if (a == "--measured") {
      o.measured = v;
    } else {
      std::fprintf(stderr, "complexity_benchmark: unknown option %s\n", a.c_str());
      usage(stderr);
      return false;
    }
    if (!ok) {
      std::fprintf(stderr, "complexity_benchmark: bad value for %s: %s\n", a.c_str(), v);
      return false;
    }
    ++i;
  }
  return true;
}

cx::Arithmetic arithmetic_of(mcu::Format f) {
  // float and double take the IEEE kernels (full products mirrored, finiteness reductions).
  return (f == mcu::Format::q16_16 || f == mcu::Format::q1_31) ? cx::Arithmetic::fixed
                                                               : cx::Arithmetic::ieee;
}

std::vector<const mcu::CostProfile*> selected_profiles(const Options& o) {
  std::vector<const mcu::CostProfile*> out;
  for (const auto& pr : mcu::profiles) {
    if (std::find(o.formats.begin(), o.formats.end(), pr.format) == o.formats.end()) continue;
    if (o.mcu_filter != "all" && !lower_contains(pr.mcu, o.mcu_filter)) continue;
    out.push_back(&pr);
  }
  return out;
}

std::string profile_label(const mcu::CostProfile& pr) {
  return std::string(pr.mcu) + " " + mcu::to_string(pr.format) + " (" + pr.basis + ")";
}

bool make_dirs(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && ::mkdir(partial.c_str(), 0777) != 0 && errno != EEXIST) return false;
    }
    if (i < path.size()) partial += path[i];
  }
  return true;
}

std::string calls_text(const cx::Calls& c) {
  std::string s;
  auto add = [&s](const char* name, cx::count_t k) {
    if (k == 0) return;
    if (!s.empty()) s += ' ';
    s += name;
    s += 'x';
    s += std::to_string(k);
  };
  add("f", c.f);
  add("df", c.f_jacobian);
  add("Q", c.q);
  add("h", c.h);
  add("dh", c.h_jacobian);
  add("R", c.r);
  return s.empty() ? "-" : s;
}

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The point table: one row per filter (and per number format when the counts differ).
void print_point_table(const Options& o, const std::vector<const mcu::CostProfile*>& profiles) {
  std::printf("\n== operations per step (predict + update), n=%d m=%d p=%d, at %.4g Hz\n", o.n, o.m,
              o.p, o.rate_hz);
  std::printf("   predicted time per step and CPU load; user model functions (f, h, Jacobians, Q, R)\n"
              "   are not arithmetic of the filter: they are listed as calls and not priced here.\n");
  for (auto fmt : o.formats) {
    const auto arith = arithmetic_of(fmt);
    std::printf("\n-- %s arithmetic (%s)\n", mcu::to_string(fmt),
                arith == cx::Arithmetic::fixed
                    ? "triangle kernels, a division per value"
                    : "IEEE kernels: full products mirrored, finiteness reductions, reciprocal per pivot");
    std::printf("%-14s %4s %3s %3s %7s %7s %5s %5s %8s  %-22s", "filter", "n", "m", "p", "adds",
                "muls", "divs", "sqrts", "total", "calls");
    for (const auto* pr : profiles)
      if (pr->format == fmt) std::printf(" | %-26s", profile_label(*pr).c_str());
    std::printf("\n");
    for (auto f : o.filters) {
      const auto c = cx::step(f, o.n, o.m, o.p, arith);
      const auto t = c.total();
      std::printf("%-14s %4d %3d %3d %7lld %7lld %5lld %5lld %8lld  %-22s", cx::to_string(f), o.n,
                  o.m, o.p, static_cast<long long>(t.adds), static_cast<long long>(t.muls),
                  static_cast<long long>(t.divs), static_cast<long long>(t.sqrts),
                  static_cast<long long>(t.total()), calls_text(c.calls()).c_str());
      for (const auto* pr : profiles) {
        if (pr->format != fmt) continue;
        const double us = mcu::seconds(*pr, t) * 1e6;
        const double load = mcu::cpu_load(*pr, t, o.rate_hz) * 100.0;
        char cell[64];
        std::snprintf(cell, sizeof cell, "%10.1f us %7.3f %%", us, load);
        std::printf(" | %-26s", cell);
      }
      std::printf("\n");
    }
  }
}

void print_op_row(const char* name, const cx::Ops& x) {
  if (x.total() == 0) return;
  std::printf("    %-24s %7lld %7lld %5lld %5lld %8lld\n", name, static_cast<long long>(x.adds),
              static_cast<long long>(x.muls), static_cast<long long>(x.divs),
              static_cast<long long>(x.sqrts), static_cast<long long>(x.total()));
}

void print_breakdown(const Options& o) {
  std::printf("\n== where the operations go (n=%d m=%d p=%d, %s arithmetic)\n", o.n, o.m, o.p,
              mcu::to_string(o.formats.front()));
  const auto arith = arithmetic_of(o.formats.front());
  for (auto f : o.filters) {
    const auto c = cx::step(f, o.n, o.m, o.p, arith);
    std::printf("  %s\n    %-24s %7s %7s %5s %5s %8s\n", cx::to_string(f), "sub-step", "adds",
                "muls", "divs", "sqrts", "total");
    print_op_row("predict: sigma points", c.predict.sigma_points);
    print_op_row("predict: state", c.predict.state);
    print_op_row("predict: covariance", c.predict.covariance);
    print_op_row("predict: finiteness", c.predict.checks);
    print_op_row("update: sigma points", c.update.sigma_points);
    print_op_row("update: innovation", c.update.innovation);
    print_op_row("update: S and factor", c.update.innovation_covariance);
    print_op_row("update: gain", c.update.gain);
    print_op_row("update: x correction", c.update.state_correction);
    print_op_row("update: P correction", c.update.covariance_correction);
    print_op_row("update: NIS", c.update.statistics);
    print_op_row("update: finiteness", c.update.checks);
    print_op_row("step total", c.total());
  }
}

int dims_m(const Options& o, int n) { return std::min(o.m, n); }

bool write_sweep_csv(const Options& o, const std::vector<const mcu::CostProfile*>& profiles,
                     const std::string& path) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) return false;
  std::fprintf(out, "filter,scalar,n,m,p,adds,muls,divs,sqrts,total,calls_f,calls_f_jacobian,"
                    "calls_h,calls_h_jacobian,mcu,basis,clock_hz,cycles,time_s,cpu_load\n");
  for (auto fmt : o.formats) {
    for (auto f : o.filters) {
      for (int n = 1; n <= o.sweep_max; ++n) {
        const int m = dims_m(o, n);
        const auto c = cx::step(f, n, m, o.p, arithmetic_of(fmt));
        const auto t = c.total();
        const auto k = c.calls();
        for (const auto* pr : profiles) {
          if (pr->format != fmt) continue;
          std::fprintf(out, "%s,%s,%d,%d,%d,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%s,%s,%.0f,%.1f,%.9g,%.9g\n",
                       cx::to_string(f), mcu::to_string(fmt), n, m, o.p,
                       static_cast<long long>(t.adds), static_cast<long long>(t.muls),
                       static_cast<long long>(t.divs), static_cast<long long>(t.sqrts),
                       static_cast<long long>(t.total()), static_cast<long long>(k.f),
                       static_cast<long long>(k.f_jacobian), static_cast<long long>(k.h),
                       static_cast<long long>(k.h_jacobian), pr->mcu, pr->basis, pr->clock_hz,
                       mcu::cycles(*pr, t), mcu::seconds(*pr, t),
                       mcu::cpu_load(*pr, t, o.rate_hz));
        }
      }
    }
  }
  return std::fclose(out) == 0;
}

void print_sweep_table(const Options& o) {
  std::printf("\n== total operations per step against n (m = min(%d, n), p = %d, %s arithmetic)\n",
              o.m, o.p, mcu::to_string(o.formats.front()));
  std::vector<int> ns;
  for (int n = 1; n <= o.sweep_max; n *= 2) ns.push_back(n);
  if (ns.back() != o.sweep_max) ns.push_back(o.sweep_max);
  std::printf("%-14s", "filter");
  for (int n : ns) std::printf(" %10s", ("n=" + std::to_string(n)).c_str());
  std::printf("\n");
  for (auto f : o.filters) {
    std::printf("%-14s", cx::to_string(f));
    for (int n : ns) {
      const auto t = cx::step(f, n, dims_m(o, n), o.p, arithmetic_of(o.formats.front())).total();
      std::printf(" %10lld", static_cast<long long>(t.total()));
    }
    std::printf("\n");
  }
}

// Largest n whose step fits budget * (1 / rate) on each profile. Costs grow monotonically in n,
// so scan up until the first n that does not fit.
bool largest_n(const Options& o, const std::vector<const mcu::CostProfile*>& profiles,
               const std::string& path) {
  constexpr int n_limit = 2048;
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (!out) return false;
  std::fprintf(out, "filter,scalar,mcu,basis,m,p,rate_hz,budget,largest_n,time_s_at_largest_n\n");
  std::printf("\n== largest n within %.3g %% CPU at %.4g Hz (m = min(%d, n), p = %d)\n",
              o.budget * 100.0, o.rate_hz, o.m, o.p);
  std::printf("%-14s", "filter");
  for (const auto* pr : profiles) std::printf(" %28s", profile_label(*pr).c_str());
  std::printf("\n");
  for (auto f : o.filters) {
    std::printf("%-14s", cx::to_string(f));
    for (const auto* pr : profiles) {
      int best = 0;
      double best_s = 0;
      for (int n = 1; n <= n_limit; ++n) {
        const auto t = cx::step(f, n, dims_m(o, n), o.p, arithmetic_of(pr->format)).total();
        if (mcu::cpu_load(*pr, t, o.rate_hz) > o.budget) break;
        best = n;
        best_s = mcu::seconds(*pr, t);
      }
      char cell[32];
      if (best == n_limit)
        std::snprintf(cell, sizeof cell, ">=%d", n_limit);
      else
        std::snprintf(cell, sizeof cell, "%d", best);
      std::printf(" %28s", cell);
      std::fprintf(out, "%s,%s,%s,%s,%d,%d,%.9g,%.9g,%d,%.9g\n", cx::to_string(f),
                   mcu::to_string(pr->format), pr->mcu, pr->basis, o.m, o.p, o.rate_hz, o.budget,
                   best, best_s);
    }
    std::printf("\n");
  }
  std::printf("   (0: not even n = 1 fits)\n");
  return std::fclose(out) == 0;
}

} // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_args(argc, argv, o)) return 2;
  const auto t0 = Clock::now();
  const auto profiles = selected_profiles(o);
  if (profiles.empty()) {
    std::fprintf(stderr, "complexity_benchmark: no cost profile matches --mcu %s --scalar\n",
                 o.mcu_filter.c_str());
    return 2;
  }
  if (!make_dirs(o.output)) {
    std::fprintf(stderr, "complexity_benchmark: cannot create %s\n", o.output.c_str());
    return 1;
  }

  std::printf("complexity_benchmark: %zu filters, %zu cost profiles, output in %s\n",
              o.filters.size(), profiles.size(), o.output.c_str());
  std::printf("cost profiles (cycles per add / mul / div / sqrt):\n");
  for (const auto* pr : profiles)
    std::printf("  %-40s %6.0f MHz  %8.2f %8.2f %8.2f %8.2f\n", profile_label(*pr).c_str(),
                pr->clock_hz / 1e6, pr->cycles.add, pr->cycles.mul, pr->cycles.div,
                pr->cycles.sqrt);

  print_point_table(o, profiles);
  print_breakdown(o);

  const std::string csv = o.output + "/complexity.csv";
  const std::string largest_csv = o.output + "/largest_n.csv";
  const auto t_sweep = Clock::now();
  std::printf("\n[%8.1f ms] sweep n = 1..%d for %zu filters x %zu profiles -> %s\n", ms_since(t0),
              o.sweep_max, o.filters.size(), profiles.size(), csv.c_str());
  if (!write_sweep_csv(o, profiles, csv)) {
    std::fprintf(stderr, "complexity_benchmark: cannot write %s\n", csv.c_str());
    return 1;
  }
  std::printf("[%8.1f ms] sweep written (%.2f ms)\n", ms_since(t0), ms_since(t_sweep));
  print_sweep_table(o);

  if (!largest_n(o, profiles, largest_csv)) {
    std::fprintf(stderr, "complexity_benchmark: cannot write %s\n", largest_csv.c_str());
    return 1;
  }
  std::printf("[%8.1f ms] largest-n search done -> %s\n", ms_since(t0), largest_csv.c_str());

  {
    std::string measured = o.measured;
    if (measured.empty()) {
      const std::size_t slash = o.output.find_last_of('/');
      const std::string parent = slash == std::string::npos ? "." : o.output.substr(0, slash);
      measured = parent + "/cortex_m0/steps.json";
    }
    microkf_bench::print_closed_loop(measured, o.output + "/closed_loop.csv");
  }

  if (o.plot) {
    const std::string png = o.output + "/complexity.png";
    const std::string cmd = std::string("\"") + MICROKF_PYTHON + "\" \"" + MICROKF_PLOT_SCRIPT +
                            "\" \"" + csv + "\" \"" + png + "\" --rate=" +
                            std::to_string(o.rate_hz) + " --budget=" + std::to_string(o.budget);
    std::printf("[%8.1f ms] plotting: %s\n", ms_since(t0), cmd.c_str());
    std::fflush(stdout);
    const int rc = std::system(cmd.c_str());
    if (rc != 0)
      std::printf("complexity_benchmark: plot script failed (exit %d); the CSV is complete\n", rc);
    else
      std::printf("[%8.1f ms] wrote %s\n", ms_since(t0), png.c_str());
  }
  std::printf("[%8.1f ms] done\n", ms_since(t0));
  return 0;
}
