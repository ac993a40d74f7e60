#include "core/io/force_plates.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

namespace anthrodyn {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trimmed(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

std::vector<std::string> splitWhitespace(const std::string& s) {
  std::vector<std::string> r;
  std::istringstream in(s);
  std::string t;
  while (in >> t) r.push_back(t);
  return r;
}

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> r;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, ',')) {
    cell = trimmed(cell);
    if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') cell = cell.substr(1, cell.size() - 2);
    r.push_back(cell);
  }
  if (!s.empty() && s.back() == ',') r.push_back("");
  return r;
}

// Which quantity a column label is: kind 0 force, 1 CoP, 2 moment; axis 0..2; scheme 0 OpenSim, 1 short.
struct ColumnRole {
  std::string prefix;
  int kind = -1, axis = -1, scheme = -1;
};

bool roleOf(const std::string& label, ColumnRole& r) {
  const std::string l = lower(label);
  static const struct {
    const char* suffix;
    int kind, axis, scheme;
  } table[] = {
      {"force_vx", 0, 0, 0}, {"force_vy", 0, 1, 0}, {"force_vz", 0, 2, 0}, {"force_px", 1, 0, 0},
      {"force_py", 1, 1, 0}, {"force_pz", 1, 2, 0}, {"torque_x", 2, 0, 0}, {"torque_y", 2, 1, 0},
      {"torque_z", 2, 2, 0}, {"copx", 1, 0, 1},     {"copy", 1, 1, 1},     {"copz", 1, 2, 1},
      {"fx", 0, 0, 1},       {"fy", 0, 1, 1},       {"fz", 0, 2, 1},       {"tx", 2, 0, 1},
      {"ty", 2, 1, 1},       {"tz", 2, 2, 1},
  };
  for (const auto& t : table) {
    if (!endsWith(l, t.suffix)) continue;
    const size_t n = l.size() - std::string(t.suffix).size();
    if (t.scheme == 1 && n > 0) {
      const char c = l[n - 1];
      if (c != '_' && c != '.' && c != '-' && c != ' ') continue;
    }
    r.prefix = label.substr(0, n);
    r.kind = t.kind;
    r.axis = t.axis;
    r.scheme = t.scheme;
    return true;
  }
  return false;
}

std::string plateName(const std::string& prefix) {
  std::string n = prefix;
  while (!n.empty() && (n.back() == '_' || n.back() == '.' || n.back() == '-' || n.back() == ' ')) n.pop_back();
  return n.empty() ? "plate" : n;
}

}  // namespace

int ForcePlateData::plateIndex(const std::string& name) const {
  for (size_t k = 0; k < plates.size(); ++k)
    if (plates[k].name == name) return static_cast<int>(k);
  return -1;
}

double forcePlateLengthUnit(const std::string& name) {
  if (name == "m") return 1.0;
  if (name == "mm") return 0.001;
  throw std::invalid_argument("force-plate length unit \"" + name + "\": must be m or mm");
}

ForcePlateData parseForcePlates(std::istream& in, const std::string& src, ForcePlateFormat format, double unit) {
  if (!(unit > 0.0) || !std::isfinite(unit))
    throw std::invalid_argument(src + ": length unit = " + std::to_string(unit) + " m: must be a positive number");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  auto fail = [&](int line, const std::string& msg) -> void {
    throw std::invalid_argument(src + ": line " + std::to_string(line) + ": " + msg);
  };
  int end_header = -1;
  for (size_t i = 0; i < lines.size(); ++i)
    if (lower(trimmed(lines[i])) == "endheader") {
      end_header = static_cast<int>(i);
      break;
    }
  if (format == ForcePlateFormat::Auto) format = end_header >= 0 ? ForcePlateFormat::Mot : ForcePlateFormat::Csv;
  const bool mot = format == ForcePlateFormat::Mot;
  long header_rows = -1, header_cols = -1;
  int header_rows_line = 0, header_cols_line = 0;
  size_t l = 0;
  if (mot) {
    if (end_header < 0)
      throw std::invalid_argument(src + ": no \"endheader\" line: expected an OpenSim .mot/.sto header ending in endheader");
    for (int i = 0; i < end_header; ++i) {
      std::string t = lower(trimmed(lines[i]));
      for (char& c : t)
        if (c == '=') c = ' ';
      const std::vector<std::string> kv = splitWhitespace(t);
      if (kv.size() != 2) continue;
      char* e = nullptr;
      const long v = std::strtol(kv[1].c_str(), &e, 10);
      const bool num = e != kv[1].c_str() && *e == '\0';
      if (kv[0] == "nrows" || kv[0] == "datarows") {
        if (!num || v < 0) fail(i + 1, kv[0] + " = \"" + kv[1] + "\": expected a non-negative integer");
        header_rows = v;
        header_rows_line = i + 1;
      } else if (kv[0] == "ncolumns" || kv[0] == "datacolumns") {
        if (!num || v < 1) fail(i + 1, kv[0] + " = \"" + kv[1] + "\": expected a positive integer");
        header_cols = v;
        header_cols_line = i + 1;
      }
    }
    l = static_cast<size_t>(end_header) + 1;
  }
  auto skippable = [&](const std::string& s) {
    const std::string t = trimmed(s);
    return t.empty() || (!mot && t[0] == '#');
  };
  while (l < lines.size() && skippable(lines[l])) ++l;
  if (l >= lines.size())
    throw std::invalid_argument(src + ": line " + std::to_string(l + 1) + ": expected a line of column labels, found the end of the file");
  const int label_line = static_cast<int>(l) + 1;
  const std::vector<std::string> labels = mot ? splitWhitespace(lines[l]) : splitComma(lines[l]);
  const int nc = static_cast<int>(labels.size());
  if (header_cols >= 0 && header_cols != nc)
    fail(label_line, std::to_string(nc) + " column labels, but line " + std::to_string(header_cols_line) + " says " +
                         std::to_string(header_cols));
  int time_col = -1;
  for (int c = 0; c < nc; ++c)
    if (lower(labels[c]) == "time") {
      if (time_col >= 0) fail(label_line, "two \"time\" columns (" + std::to_string(time_col + 1) + " and " + std::to_string(c + 1) + ")");
      time_col = c;
    }
  if (time_col < 0) fail(label_line, "no \"time\" column among the labels");

  // Plates: prefix -> column of each (kind, axis); -1 absent.
  struct Cols {
    int col[3][3] = {{-1, -1, -1}, {-1, -1, -1}, {-1, -1, -1}};
    int scheme = -1;
    std::string prefix;
  };
  std::vector<Cols> plates;
  std::map<std::string, int> by_prefix;
  for (int c = 0; c < nc; ++c) {
    ColumnRole r;
    if (!roleOf(labels[c], r)) continue;
    const std::string key = lower(r.prefix) + "#" + std::to_string(r.scheme);
    auto it = by_prefix.find(key);
    if (it == by_prefix.end()) {
      it = by_prefix.emplace(key, static_cast<int>(plates.size())).first;
      plates.push_back({});
      plates.back().scheme = r.scheme;
      plates.back().prefix = r.prefix;
    }
    Cols& p = plates[it->second];
    if (p.col[r.kind][r.axis] >= 0)
      fail(label_line, "columns " + std::to_string(p.col[r.kind][r.axis] + 1) + " and " + std::to_string(c + 1) + " are both \"" +
                           labels[c] + "\"");
    p.col[r.kind][r.axis] = c;
  }
  if (plates.empty())
    fail(label_line, "no ground reaction columns: expected <plate>force_vx/vy/vz, <plate>force_px/py/pz "
                     "(OpenSim) or <plate>Fx/Fy/Fz, <plate>COPx/COPy/COPz");
  static const char* kOs[3][3] = {{"force_vx", "force_vy", "force_vz"}, {"force_px", "force_py", "force_pz"},
                                  {"torque_x", "torque_y", "torque_z"}};
  static const char* kShort[3][3] = {{"Fx", "Fy", "Fz"}, {"COPx", "COPy", "COPz"}, {"Tx", "Ty", "Tz"}};
  for (const Cols& p : plates) {
    const auto& names = p.scheme == 0 ? kOs : kShort;
    const std::string pl = "plate \"" + plateName(p.prefix) + "\": ";
    for (int kind = 0; kind < 2; ++kind)
      for (int a = 0; a < 3; ++a)
        if (p.col[kind][a] < 0)
          fail(label_line, pl + "no column " + p.prefix + names[kind][a] + (kind == 0 ? " (force)" : " (centre of pressure)"));
    if (p.scheme == 0) {
      const int n = (p.col[2][0] >= 0) + (p.col[2][1] >= 0) + (p.col[2][2] >= 0);
      if (n != 0 && n != 3)
        for (int a = 0; a < 3; ++a)
          if (p.col[2][a] < 0) fail(label_line, pl + "no column " + p.prefix + names[2][a] + " (the free moment needs all three or none)");
    }
  }

  // Rows.
  std::vector<std::vector<double>> rows;
  std::vector<int> row_line;
  for (++l; l < lines.size(); ++l) {
    if (skippable(lines[l])) continue;
    const int line = static_cast<int>(l) + 1;
    const std::vector<std::string> cells = mot ? splitWhitespace(lines[l]) : splitComma(lines[l]);
    if (static_cast<int>(cells.size()) != nc)
      fail(line, std::to_string(cells.size()) + " values, expected " + std::to_string(nc) + " (the column labels of line " +
                     std::to_string(label_line) + ")");
    std::vector<double> v(nc);
    for (int c = 0; c < nc; ++c) {
      const std::string& s = cells[c];
      char* e = nullptr;
      v[c] = std::strtod(s.c_str(), &e);
      const std::string where = "column " + std::to_string(c + 1) + " (" + labels[c] + ")";
      if (s.empty() || e == s.c_str() || *e != '\0') fail(line, where + ": \"" + s + "\" is not a number");
      if (!std::isfinite(v[c])) fail(line, where + " = " + s + ": expected a finite number");
    }
    if (!rows.empty() && !(v[time_col] > rows.back()[time_col])) {
      std::ostringstream o;
      o << std::setprecision(10) << "time " << v[time_col] << " is not after the previous row's " << rows.back()[time_col]
        << " (line " << row_line.back() << "): rows must be sorted by time, without repeats";
      fail(line, o.str());
    }
    rows.push_back(std::move(v));
    row_line.push_back(line);
  }
  if (rows.empty()) fail(static_cast<int>(lines.size()), "no data rows after the column labels");
  if (header_rows >= 0 && header_rows != static_cast<long>(rows.size()))
    fail(header_rows_line, "the header says " + std::to_string(header_rows) + " rows, the file has " + std::to_string(rows.size()));

  ForcePlateData d;
  d.source = src;
  const int N = static_cast<int>(rows.size());
  d.time.resize(N);
  for (int k = 0; k < N; ++k) d.time[k] = rows[k][time_col];
  for (const Cols& p : plates) {
    ForcePlate fp;
    fp.name = plateName(p.prefix);
    if (d.plateIndex(fp.name) >= 0) fail(label_line, "two plates named \"" + fp.name + "\"");
    fp.force.setZero(N, 3);
    fp.cop.setZero(N, 3);
    fp.torque.setZero(N, 3);
    for (int k = 0; k < N; ++k)
      for (int a = 0; a < 3; ++a) {
        fp.force(k, a) = rows[k][p.col[0][a]];
        fp.cop(k, a) = unit * rows[k][p.col[1][a]];
        if (p.col[2][a] >= 0) fp.torque(k, a) = unit * rows[k][p.col[2][a]];
      }
    d.plates.push_back(std::move(fp));
  }
  return d;
}

ForcePlateData readForcePlates(const std::string& path, double unit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("force plates \"" + path + "\": cannot open (missing or unreadable)");
  const std::string l = lower(path);
  const ForcePlateFormat f = endsWith(l, ".mot") || endsWith(l, ".sto") ? ForcePlateFormat::Mot
                             : endsWith(l, ".csv")                      ? ForcePlateFormat::Csv
                                                                        : ForcePlateFormat::Auto;
  return parseForcePlates(in, path, f, unit);
}

void writeForcePlatesMot(std::ostream& out, const ForcePlateData& d, int digits) {
  std::ostringstream o;
  o << std::setprecision(digits);
  const int N = static_cast<int>(d.time.size()), nc = 1 + 9 * static_cast<int>(d.plates.size());
  o << (d.source.empty() ? "grf.mot" : d.source) << "\nversion=1\nnRows=" << N << "\nnColumns=" << nc
    << "\ninDegrees=no\nendheader\ntime";
  static const char* kNames[9] = {"force_vx", "force_vy", "force_vz", "force_px", "force_py",
                                  "force_pz", "torque_x", "torque_y", "torque_z"};
  for (const ForcePlate& p : d.plates)
    for (const char* n : kNames) o << "\t" << p.name << "_" << n;
  o << "\n";
  for (int k = 0; k < N; ++k) {
    o << d.time[k];
    for (const ForcePlate& p : d.plates) {
      for (int a = 0; a < 3; ++a) o << "\t" << p.force(k, a);
      for (int a = 0; a < 3; ++a) o << "\t" << p.cop(k, a);
      for (int a = 0; a < 3; ++a) o << "\t" << p.torque(k, a);
    }
    o << "\n";
  }
  out << o.str();
}

}  // namespace anthrodyn
