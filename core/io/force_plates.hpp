// Force-plate (ground reaction) files as labs export them: OpenSim's .mot / .sto storage
// files and plain CSV.
//
// .mot / .sto (OpenSim Storage): header lines up to a line "endheader" (keys "nRows=N",
// "nColumns=N" or the older "datarows N", "datacolumns N" are checked against the data when
// present), then one line of column labels and rows of numbers, whitespace separated.
// CSV: lines starting with '#' and empty lines are skipped; the first other line holds the
// column labels, then rows of numbers, comma separated.
//
// Columns (labels case-insensitive; any other columns are ignored):
//   time                                              required, strictly increasing [s]
//   per plate, <p> being the plate's label prefix (e.g. "ground_", "1_ground_", "r_", "FP1_"):
//   OpenSim names  <p>force_vx <p>force_vy <p>force_vz     force on the body [N]
//                  <p>force_px <p>force_py <p>force_pz     centre of pressure [length unit]
//                  <p>torque_x <p>torque_y <p>torque_z     free moment about the CoP [N length unit]
//                                                          (all three or none: none = zero)
//   short names    <p>Fx <p>Fy <p>Fz, <p>COPx <p>COPy <p>COPz, optionally <p>Tx <p>Ty <p>Tz
//                  (any subset of the moment; absent components are zero); here <p> is empty
//                  or ends in '_', '.', '-' or ' '.
// The vectors are read as they are in the file (its axes: OpenSim's lab frame is Y up); the
// length unit (metres by default) scales centres of pressure and moments to SI.
// Every malformed input is a std::invalid_argument naming the file, the line and, for values,
// the column: missing header end, a missing force/CoP component of a plate, a row with the
// wrong number of values, a non-number, NaN or infinity, time not strictly increasing, no
// rows, no plate columns.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct ForcePlate {
  std::string name;  ///< label prefix without its trailing separator ("ground", "1_ground", "FP1"; "plate" if empty)
  MatX force;        ///< samples x 3 [N]
  MatX cop;          ///< samples x 3 [m]
  MatX torque;       ///< samples x 3, free moment [N m] (zero when the file has none)
};

struct ForcePlateData {
  std::string source;  ///< file name, for messages
  VecX time;           ///< samples [s], strictly increasing
  std::vector<ForcePlate> plates;
  int plateIndex(const std::string& name) const;  ///< -1 if absent
};

enum class ForcePlateFormat { Auto, Mot, Csv };

/// Auto: Mot if the text has an "endheader" line, else Csv. length_unit_m: metres per
/// length unit of the CoP columns (1 for m, 0.001 for mm).
ForcePlateData parseForcePlates(std::istream& in, const std::string& source, ForcePlateFormat format = ForcePlateFormat::Auto,
                                double length_unit_m = 1.0);
/// By extension: .mot / .sto -> Mot, .csv -> Csv, else Auto.
ForcePlateData readForcePlates(const std::string& path, double length_unit_m = 1.0);
/// "m" -> 1, "mm" -> 0.001; throws std::invalid_argument otherwise.
double forcePlateLengthUnit(const std::string& name);

/// OpenSim .mot with the OpenSim column names (plate k labelled "<name>_"), 10 significant
/// digits by default; parseForcePlates reads it back.
void writeForcePlatesMot(std::ostream& out, const ForcePlateData& data, int digits = 10);

}  // namespace anthrodyn
