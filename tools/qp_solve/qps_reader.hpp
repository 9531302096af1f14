#pragma once
// Host-only reader of QPS files (fixed or free MPS with a QUADOBJ section), as used by the
// Maros-Meszaros convex QP test set:
//   minimise 1/2 x'Qx + c'x + c0   s.t.  rl <= A x <= ru,  lb <= x <= ub.
// Sections: NAME, ROWS (N/E/L/G), COLUMNS, RHS (objective-row entry gives c0 = -value), RANGES,
// BOUNDS (UP/LO/FX/FR/MI/PL), QUADOBJ (lower triangle, mirrored), ENDATA. Whitespace tokens
// (names without spaces). Every error is reported with its line number; nothing throws.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "ecodrive/qp/dense_qp.hpp"

namespace ecodrive::qps {

/// A QP read from a QPS file, dense, row-major A and full symmetric Q.
struct QpsData {
  std::string name;
  int n = 0;                       ///< variables
  int m = 0;                       ///< constraint rows (E/L/G)
  std::vector<std::string> col_names;
  std::vector<std::string> row_names;
  std::vector<double> Q;           ///< n x n, Q[i*n+j]
  std::vector<double> c;           ///< n
  double c0 = 0.0;                 ///< objective constant
  std::vector<double> A;           ///< m x n, A[i*n+j]
  std::vector<double> rl, ru;      ///< row limits
  std::vector<double> lb, ub;      ///< variable bounds
};

/// A reader error: 1-based line (0 when not tied to a line) and message.
struct QpsError {
  int line = 0;
  std::string message;
};

namespace detail {

/// Whitespace-separated fields of one line (free-MPS tokenisation).
inline std::vector<std::string> tokens(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

/// Parse a whole field as a finite double (no trailing characters, no inf/nan).
inline bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0' && std::isfinite(v);
}

}  // namespace detail

/// Parse QPS text; on failure returns false and fills err (line number + message).
inline bool parse_qps(std::istream& in, QpsData& d, QpsError& err) {
  using detail::parse_number;
  d = QpsData{};
  enum class Sec { kNone, kName, kRows, kColumns, kRhs, kRanges, kBounds, kQuad, kEnd };
  Sec sec = Sec::kNone;
  std::string obj_row;
  std::unordered_map<std::string, int> row_index;  // constraint rows
  std::unordered_map<std::string, int> col_index;
  std::unordered_map<std::string, char> row_type;  // incl. N rows
  std::vector<char> types;
  // Sparse entries collected before n, m are final.
  struct Entry { int i; int j; double v; };
  std::vector<Entry> a_entries;
  std::vector<Entry> q_entries;
  std::vector<std::pair<int, double>> c_entries;
  std::vector<double> rhs;
  std::vector<double> range;
  std::vector<char> has_range;
  struct Bnd { int line; std::string type; int col; double v; };
  std::vector<Bnd> bounds;
  std::string line;
  int ln = 0;
  auto fail = [&](const std::string& msg) {
    err.line = ln;
    err.message = msg;
    return false;
  };
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '*') continue;
    const std::vector<std::string> t = detail::tokens(line);
    if (t.empty()) continue;
    if (line[0] != ' ' && line[0] != '\t') {  // section header
      const std::string& h = t[0];
      if (h == "NAME") { sec = Sec::kName; d.name = t.size() > 1 ? t[1] : ""; }
      else if (h == "ROWS") sec = Sec::kRows;
      else if (h == "COLUMNS") sec = Sec::kColumns;
      else if (h == "RHS") sec = Sec::kRhs;
      else if (h == "RANGES") sec = Sec::kRanges;
      else if (h == "BOUNDS") sec = Sec::kBounds;
      else if (h == "QUADOBJ" || h == "QMATRIX") sec = Sec::kQuad;
      else if (h == "ENDATA") { sec = Sec::kEnd; break; }
      else return fail("unknown section '" + h + "'");
      if (sec != Sec::kName && t.size() > 1) return fail("unexpected text after section " + h);
      if (h == "QMATRIX") return fail("QMATRIX (full matrix) is not supported, use QUADOBJ");
      continue;
    }
    switch (sec) {
      case Sec::kNone:
      case Sec::kName:
        return fail("data line before the ROWS section");
      case Sec::kRows: {
        if (t.size() != 2) return fail("ROWS line needs 'type name'");
        const std::string& ty = t[0];
        if (ty.size() != 1 || std::string("NELG").find(ty[0]) == std::string::npos)
          return fail("unknown row type '" + ty + "'");
        if (row_type.count(t[1]) != 0) return fail("duplicate row '" + t[1] + "'");
        row_type[t[1]] = ty[0];
        if (ty[0] == 'N') {
          if (obj_row.empty()) obj_row = t[1];
        } else {
          row_index[t[1]] = d.m++;
          d.row_names.push_back(t[1]);
          types.push_back(ty[0]);
        }
        break;
      }
      case Sec::kColumns: {
        if (t.size() >= 2 && (t[1] == "'MARKER'" || (t.size() > 2 && t[2] == "'MARKER'")))
          return fail("integer MARKER lines are not supported (QP must be continuous)");
        if (t.size() != 3 && t.size() != 5) return fail("COLUMNS line needs 'col row value [row value]'");
        auto it = col_index.find(t[0]);
        int j = 0;
        if (it == col_index.end()) {
          j = d.n++;
          col_index[t[0]] = j;
          d.col_names.push_back(t[0]);
        } else {
          j = it->second;
        }
        for (std::size_t k = 1; k + 1 < t.size(); k += 2) {
          double v = 0.0;
          if (!parse_number(t[k + 1], v)) return fail("bad number '" + t[k + 1] + "'");
          auto rt = row_type.find(t[k]);
          if (rt == row_type.end()) return fail("unknown row '" + t[k] + "'");
          if (rt->second == 'N') {
            if (t[k] == obj_row) c_entries.push_back({j, v});
          } else {
            a_entries.push_back({row_index[t[k]], j, v});
          }
        }
        break;
      }
      case Sec::kRhs:
      case Sec::kRanges: {
        // Optional set name: 'set row value [row value]' or 'row value [row value]'.
        std::size_t first = (t.size() % 2 == 1) ? 1 : 0;
        if (t.size() < 2 || t.size() > 5) return fail("RHS/RANGES line needs '[set] row value [row value]'");
        if (rhs.empty()) { rhs.assign(static_cast<std::size_t>(d.m), 0.0); range.assign(static_cast<std::size_t>(d.m), 0.0); has_range.assign(static_cast<std::size_t>(d.m), 0); }
        for (std::size_t k = first; k + 1 < t.size(); k += 2) {
          double v = 0.0;
          if (!parse_number(t[k + 1], v)) return fail("bad number '" + t[k + 1] + "'");
          auto rt = row_type.find(t[k]);
          if (rt == row_type.end()) return fail("unknown row '" + t[k] + "'");
          if (rt->second == 'N') {
            if (sec == Sec::kRanges) return fail("RANGES on the objective row");
            if (t[k] == obj_row) d.c0 = -v;
            continue;
          }
          const auto i = static_cast<std::size_t>(row_index[t[k]]);
          if (sec == Sec::kRhs) rhs[i] = v;
          else { range[i] = v; has_range[i] = 1; }
        }
        break;
      }
      case Sec::kBounds: {
        if (t.empty()) break;
        const std::string& ty = t[0];
        const bool valued = ty == "UP" || ty == "LO" || ty == "FX";
        const bool free = ty == "FR" || ty == "MI" || ty == "PL";
        if (!valued && !free) {
          if (ty == "BV" || ty == "LI" || ty == "UI" || ty == "SC")
            return fail("integer bound type '" + ty + "' is not supported");
          return fail("unknown bound type '" + ty + "'");
        }
        std::string col;
        double v = 0.0;
        if (valued) {
          if (t.size() != 3 && t.size() != 4) return fail("bound line needs 'type [set] column value'");
          col = t[t.size() - 2];
          if (!parse_number(t.back(), v)) return fail("bad number '" + t.back() + "'");
        } else {
          if (t.size() != 2 && t.size() != 3) return fail("bound line needs 'type [set] column'");
          col = t.back();
        }
        auto it = col_index.find(col);
        if (it == col_index.end()) return fail("unknown column '" + col + "'");
        bounds.push_back({ln, ty, it->second, v});
        break;
      }
      case Sec::kQuad: {
        if (t.size() != 3) return fail("QUADOBJ line needs 'column column value'");
        auto a = col_index.find(t[0]);
        auto b = col_index.find(t[1]);
        if (a == col_index.end()) return fail("unknown column '" + t[0] + "'");
        if (b == col_index.end()) return fail("unknown column '" + t[1] + "'");
        double v = 0.0;
        if (!parse_number(t[2], v)) return fail("bad number '" + t[2] + "'");
        q_entries.push_back({a->second, b->second, v});
        break;
      }
      case Sec::kEnd:
        break;
    }
  }
  if (sec != Sec::kEnd) { ++ln; return fail("missing ENDATA"); }
  if (obj_row.empty()) { err.line = 0; err.message = "no objective (N) row"; return false; }
  if (d.n == 0) { err.line = 0; err.message = "no columns"; return false; }
  const auto n = static_cast<std::size_t>(d.n);
  const auto m = static_cast<std::size_t>(d.m);
  d.Q.assign(n * n, 0.0);
  d.c.assign(n, 0.0);
  d.A.assign(m * n, 0.0);
  d.lb.assign(n, 0.0);
  d.ub.assign(n, ecodrive::qp::kInf);
  d.rl.assign(m, 0.0);
  d.ru.assign(m, 0.0);
  for (const auto& e : a_entries) d.A[static_cast<std::size_t>(e.i) * n + static_cast<std::size_t>(e.j)] += e.v;
  for (const auto& e : c_entries) d.c[static_cast<std::size_t>(e.first)] += e.second;
  for (const auto& e : q_entries) {
    const auto i = static_cast<std::size_t>(e.i);
    const auto j = static_cast<std::size_t>(e.j);
    d.Q[i * n + j] = e.v;
    d.Q[j * n + i] = e.v;
  }
  if (rhs.empty()) { rhs.assign(m, 0.0); range.assign(m, 0.0); has_range.assign(m, 0); }
  const double inf = ecodrive::qp::kInf;
  for (std::size_t i = 0; i < m; ++i) {
    const double b = rhs[i];
    const double r = range[i];
    switch (types[i]) {
      case 'E':
        d.rl[i] = b; d.ru[i] = b;
        if (has_range[i] != 0) { if (r > 0) d.ru[i] = b + r; else d.rl[i] = b + r; }
        break;
      case 'L':
        d.rl[i] = has_range[i] != 0 ? b - std::fabs(r) : -inf; d.ru[i] = b;
        break;
      default:  // 'G'
        d.rl[i] = b; d.ru[i] = has_range[i] != 0 ? b + std::fabs(r) : inf;
        break;
    }
  }
  std::vector<char> lo_set(n, 0);
  for (const auto& bd : bounds) {
    const auto j = static_cast<std::size_t>(bd.col);
    if (bd.type == "UP") {
      d.ub[j] = bd.v;
      if (bd.v < 0.0 && lo_set[j] == 0 && d.lb[j] == 0.0) d.lb[j] = -inf;  // MPS convention
    } else if (bd.type == "LO") { d.lb[j] = bd.v; lo_set[j] = 1; }
    else if (bd.type == "FX") { d.lb[j] = bd.v; d.ub[j] = bd.v; lo_set[j] = 1; }
    else if (bd.type == "FR") { d.lb[j] = -inf; d.ub[j] = inf; lo_set[j] = 1; }
    else if (bd.type == "MI") { d.lb[j] = -inf; lo_set[j] = 1; }
    else { d.ub[j] = inf; }  // PL
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (d.lb[j] > d.ub[j]) {
      err.line = 0;
      err.message = "column '" + d.col_names[j] + "' has lower bound > upper bound";
      return false;
    }
  }
  return true;
}

/// Read a QPS file; false with err on failure (file errors have line 0).
inline bool read_qps(const std::string& path, QpsData& d, QpsError& err) {
  std::ifstream f(path);
  if (!f) {
    err.line = 0;
    err.message = "cannot open '" + path + "'";
    return false;
  }
  return parse_qps(f, d, err);
}

/// Copy a QpsData into a solver Problem (Q -> H, c -> f); false if it exceeds the capacity.
template <int NMax, int MMax>
bool to_problem(const QpsData& d, ecodrive::qp::Problem<NMax, MMax>& p) {
  if (d.n > NMax || d.m > MMax) return false;
  const auto n = static_cast<std::size_t>(d.n);
  p.n = d.n;
  p.m = d.m;
  p.H.setZero();
  p.A.setZero();
  for (int i = 0; i < d.n; ++i) {
    for (int j = 0; j < d.n; ++j) p.H(i, j) = d.Q[static_cast<std::size_t>(i) * n + static_cast<std::size_t>(j)];
    p.f(i) = d.c[static_cast<std::size_t>(i)];
    p.lb(i) = d.lb[static_cast<std::size_t>(i)];
    p.ub(i) = d.ub[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < d.m; ++i) {
    for (int j = 0; j < d.n; ++j) p.A(i, j) = d.A[static_cast<std::size_t>(i) * n + static_cast<std::size_t>(j)];
    p.bl(i) = d.rl[static_cast<std::size_t>(i)];
    p.bu(i) = d.ru[static_cast<std::size_t>(i)];
  }
  return true;
}

/// Capacity of the host instance used for QPS files (covers the Maros-Meszaros subset).
inline constexpr int kQpsNMax = 500;
inline constexpr int kQpsMMax = 400;

}  // namespace ecodrive::qps
