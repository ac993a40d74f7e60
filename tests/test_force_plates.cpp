// Force-plate files (core/io/force_plates.hpp): OpenSim .mot (both header styles) and CSV,
// both column namings, units, the writer round trip, and every malformed input named by
// file, line and column.
#include <gtest/gtest.h>

#include <functional>
#include <sstream>

#include "core/io/force_plates.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

ForcePlateData parseText(const std::string& text, const std::string& src = "grf.mot",
                         ForcePlateFormat f = ForcePlateFormat::Auto, double unit = 1.0) {
  std::istringstream in(text);
  return parseForcePlates(in, src, f, unit);
}


const char* kHeader = "walk_grf.mot\nversion=1\nnRows=2\nnColumns=10\ninDegrees=no\nendheader\n";
const char* kLabels = "time\tground_force_vx\tground_force_vy\tground_force_vz\tground_force_px\tground_force_py\t"
                      "ground_force_pz\tground_torque_x\tground_torque_y\tground_torque_z\n";

}  // namespace

TEST(ForcePlates, OpenSimMotBothHeadersAndTwoPlates) {
  // Old-style header (datacolumns/datarows), two plates with OpenSim's "1_" prefix.
  const std::string text =
      "subject01_walk1_grf.mot\ndatacolumns 19\ndatarows 2\nrange 0 0.001\nendheader\n"
      "time ground_force_vx ground_force_vy ground_force_vz ground_force_px ground_force_py ground_force_pz "
      "1_ground_force_vx 1_ground_force_vy 1_ground_force_vz 1_ground_force_px 1_ground_force_py 1_ground_force_pz "
      "ground_torque_x ground_torque_y ground_torque_z 1_ground_torque_x 1_ground_torque_y 1_ground_torque_z\n"
      "0 1 700 2 0.1 0 0.2 3 300 4 0.5 0 0.6 0 5 0 0 6 0\n"
      "0.001 1.5 710 2.5 0.11 0 0.21 3.5 310 4.5 0.51 0 0.61 0 5.5 0 0 6.5 0\n";
  const ForcePlateData d = parseText(text);
  ASSERT_EQ(d.plates.size(), 2u);
  EXPECT_EQ(d.plates[0].name, "ground");
  EXPECT_EQ(d.plates[1].name, "1_ground");
  EXPECT_EQ(d.plateIndex("1_ground"), 1);
  EXPECT_EQ(d.plateIndex("nope"), -1);
  ASSERT_EQ(d.time.size(), 2);
  EXPECT_DOUBLE_EQ(d.time[1], 0.001);
  EXPECT_DOUBLE_EQ(d.plates[0].force(1, 1), 710);
  EXPECT_DOUBLE_EQ(d.plates[1].cop(0, 2), 0.6);
  EXPECT_DOUBLE_EQ(d.plates[0].torque(1, 1), 5.5);
  EXPECT_DOUBLE_EQ(d.plates[1].torque(1, 1), 6.5);
  // New-style header, torques absent: zero free moment.
  const ForcePlateData e = parseText(std::string(kHeader).replace(std::string(kHeader).find("nColumns=10"), 11, "nColumns=7") +
                                     "time\tr_ground_force_vx\tr_ground_force_vy\tr_ground_force_vz\tr_ground_force_px\t"
                                     "r_ground_force_py\tr_ground_force_pz\n0\t1\t2\t3\t4\t5\t6\n1\t1\t2\t3\t4\t5\t6\n");
  ASSERT_EQ(e.plates.size(), 1u);
  EXPECT_EQ(e.plates[0].name, "r_ground");
  EXPECT_EQ(e.plates[0].torque.norm(), 0.0);
}

TEST(ForcePlates, CsvShortNamesUnitsAndRoundTrip) {
  const std::string csv =
      "# exported by a lab system\n\n"
      "\"time\",FP1_Fx,FP1_Fy,FP1_Fz,FP1_COPx,FP1_COPy,FP1_COPz,FP1_Tz,other\n"
      "0.0, 10, 700, -5, 120, 0, 340, 2500, 7\n"
      "0.01, 11, 705, -6, 121, 0, 341, 2600, 8\n";
  const ForcePlateData d = parseText(csv, "plates.csv", ForcePlateFormat::Auto, forcePlateLengthUnit("mm"));
  ASSERT_EQ(d.plates.size(), 1u);
  EXPECT_EQ(d.plates[0].name, "FP1");
  EXPECT_DOUBLE_EQ(d.plates[0].force(1, 1), 705);
  EXPECT_NEAR(d.plates[0].cop(0, 0), 0.120, 1e-15);  // mm -> m
  EXPECT_NEAR(d.plates[0].cop(1, 2), 0.341, 1e-15);
  EXPECT_NEAR(d.plates[0].torque(0, 2), 2.5, 1e-15);  // N mm -> N m
  EXPECT_EQ(d.plates[0].torque(0, 0), 0.0);
  // Writer -> reader keeps every value to its digits.
  std::stringstream io;
  writeForcePlatesMot(io, d, 15);
  const ForcePlateData r = parseForcePlates(io, "round.mot");
  ASSERT_EQ(r.plates.size(), 1u);
  EXPECT_EQ(r.plates[0].name, "FP1");
  EXPECT_LT((r.plates[0].force - d.plates[0].force).norm(), 1e-12);
  EXPECT_LT((r.plates[0].cop - d.plates[0].cop).norm(), 1e-15);
  EXPECT_LT((r.plates[0].torque - d.plates[0].torque).norm(), 1e-14);
  EXPECT_LT((r.time - d.time).norm(), 1e-15);
  EXPECT_THROW(forcePlateLengthUnit("km"), std::invalid_argument);
}

TEST(ForcePlates, MalformedFilesNameFileLineAndColumn) {
  const std::string h = kHeader, l = kLabels;
  const std::string row1 = "0\t1\t700\t2\t0.1\t0\t0.2\t0\t1\t0\n", row2 = "0.01\t1\t701\t2\t0.1\t0\t0.2\t0\t1\t0\n";
  const std::pair<std::string, std::string> cases[] = {
      {h + l + row1 + "0.01\t1\tnan\t2\t0.1\t0\t0.2\t0\t1\t0\n", "grf.mot: line 9: column 3 (ground_force_vy) = nan: expected a finite number"},
      {h + l + row1 + "0.01\t1\tabc\t2\t0.1\t0\t0.2\t0\t1\t0\n", "grf.mot: line 9: column 3 (ground_force_vy): \"abc\" is not a number"},
      {h + l + row2 + row1, "grf.mot: line 9: time 0 is not after the previous row's 0.01 (line 8): rows must be sorted by time"},
      {h + l + row1 + row1, "grf.mot: line 9: time 0 is not after the previous row's 0 (line 8)"},
      {h + l + row1 + "0.01\t1\t701\t2\t0.1\t0\t0.2\t0\t1\n", "grf.mot: line 9: 9 values, expected 10 (the column labels of line 7)"},
      {h + l + row1, "grf.mot: line 3: the header says 2 rows, the file has 1"},
      {h + "time\tground_force_vx\tground_force_vy\tground_force_px\tground_force_py\tground_force_pz\t"
             "ground_torque_x\tground_torque_y\tground_torque_z\tx\n" + row1 + row2,
       "grf.mot: line 7: plate \"ground\": no column ground_force_vz (force)"},
      {h + "time\tground_force_vx\tground_force_vy\tground_force_vz\tground_force_px\tground_force_py\tground_force_pz\t"
             "ground_torque_x\tground_torque_y\tx\n" + row1 + row2,
       "grf.mot: line 7: plate \"ground\": no column ground_torque_z (the free moment needs all three or none)"},
      {h + "t\tground_force_vx\tground_force_vy\tground_force_vz\tground_force_px\tground_force_py\tground_force_pz\t"
             "ground_torque_x\tground_torque_y\tground_torque_z\n" + row1 + row2,
       "grf.mot: line 7: no \"time\" column"},
      {h + "time\ta\tb\tc\td\te\tf\tg\th\ti\n" + row1 + row2, "grf.mot: line 7: no ground reaction columns"},
      {h + l, "grf.mot: line 7: no data rows"},
      {std::string("grf.mot\nnRows=x\nendheader\n") + l + row1, "grf.mot: line 2: nrows = \"x\": expected a non-negative integer"},
      {std::string("grf.mot\nnColumns=4\nendheader\n") + l + row1, "grf.mot: line 4: 10 column labels, but line 2 says 4"},
      {"grf.mot\nendheader\n", "grf.mot: line 3: expected a line of column labels"},
  };
  for (const auto& c : cases) {
    const std::string msg = test::errorMessage([&] { parseText(c.first); });
    EXPECT_NE(msg.find(c.second), std::string::npos) << "expected: " << c.second << "\n   got: " << msg;
  }
  // A .mot without its header end, and a file that is not there.
  EXPECT_NE(test::errorMessage([&] { parseText(l + row1, "grf.mot", ForcePlateFormat::Mot); }).find("no \"endheader\" line"),
            std::string::npos);
  EXPECT_NE(test::errorMessage([] { readForcePlates("/nonexistent/grf.mot"); }).find("/nonexistent/grf.mot\": cannot open"),
            std::string::npos);
  EXPECT_NE(test::errorMessage([&] { parseText(h + l + row1, "grf.mot", ForcePlateFormat::Auto, -1.0); }).find("length unit"),
            std::string::npos);
}
