// The `anthrodyn` command-line tool, run as a separate process (ANTHRODYN_CLI).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/human/human.hpp"
#include "core/io/model_io.hpp"
#include "core/io/urdf.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::relDiff;

namespace {

struct CliRun {
  int code;
  std::string out, err;
};

std::string tmpDir() {
  static std::string dir = [] {
    char tmpl[] = "/tmp/anthrodyn_cli_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  return dir;
}
std::string tmp(const std::string& name) { return tmpDir() + "/" + name; }

// Removes the scratch directory after all tests.
struct ScratchCleanup : ::testing::Environment {
  void TearDown() override { std::filesystem::remove_all(tmpDir()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

using anthrodyn::test::readText;
void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

CliRun run(const std::string& args) {
  const std::string out = tmp("stdout.txt"), err = tmp("stderr.txt");
  const std::string cmd = std::string(ANTHRODYN_CLI) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int st = std::system(cmd.c_str());
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, readText(out), readText(err)};
}

int countLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// Bad input: exit code 2 and exactly one line on stderr containing every part.
void expectBadInput(const std::string& args, std::initializer_list<const char*> parts) {
  const CliRun r = run(args);
  EXPECT_EQ(r.code, 2) << args << "\nstderr: " << r.err;
  EXPECT_EQ(countLines(r.err), 1) << args << "\nstderr: " << r.err;
  for (const char* p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << args << "\nstderr lacks \"" << p << "\": " << r.err;
}

std::string jsonLine(const std::string& k1, const VecX& a, const std::string& k2, const VecX& b, const std::string& k3,
                     const VecX& c) {
  nlohmann::json j;
  j[k1] = std::vector<double>(a.data(), a.data() + a.size());
  j[k2] = std::vector<double>(b.data(), b.data() + b.size());
  j[k3] = std::vector<double>(c.data(), c.data() + c.size());
  return j.dump() + "\n";
}

std::vector<VecX> parseOutput(const std::string& out, const char* key) {
  std::vector<VecX> res;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    const auto v = j.at(key).get<std::vector<double>>();
    res.push_back(Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size())));
  }
  return res;
}

const std::string kHumanoid = test::sourcePath("data/models/humanoid.json");
const std::string kPendulum = test::sourcePath("data/models/pendulum.json");

struct States {
  std::vector<VecX> q, v, x;
};
States randomStates(const Model& m, unsigned seed, int n, const std::string& path, const char* xkey) {
  std::mt19937 rng(seed);
  States s;
  std::string text;
  for (int k = 0; k < n; ++k) {
    s.q.push_back(m.randomConfiguration(rng));
    s.v.push_back(test::randomVector(rng, m.nv));
    s.x.push_back(test::randomVector(rng, m.nv, 5.0));
    text += jsonLine("q", s.q.back(), "v", s.v.back(), xkey, s.x.back());
  }
  writeText(path, text);
  return s;
}

}  // namespace

TEST(Cli, HelpAndPerCommandHelp) {
  CliRun r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"fd", "id", "simulate", "human", "scene"}) EXPECT_NE(r.out.find(c), std::string::npos) << c;
  for (const char* c : {"fd", "id", "simulate", "human", "scene", "convert", "example"}) {
    r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find(std::string("usage: anthrodyn ") + c), std::string::npos) << c;
  }
  EXPECT_NE(run("fd --help").out.find("--states"), std::string::npos);
  EXPECT_EQ(run("help simulate").code, 0);
}

TEST(Cli, ForwardDynamicsMatchesLibrary) {
  const Model m = readModelJsonFile(kHumanoid);
  const States s = randomStates(m, 3, 5, tmp("fd.jsonl"), "tau");
  Data d(m);
  for (const char* alg : {"aba", "crba", "lagrange"}) {
    const CliRun r = run("fd --model " + kHumanoid + " --states " + tmp("fd.jsonl") + " --algorithm " + alg);
    ASSERT_EQ(r.code, 0) << alg << ": " << r.err;
    const auto a = parseOutput(r.out, "a");
    ASSERT_EQ(a.size(), 5u);
    for (int k = 0; k < 5; ++k) {
      // aba: the same algorithm on the same numbers (printing round-trips exactly), but
      // the CLI binary may be built from a different revision of the library and random
      // Euler angles come near gimbal lock, so rounding differences are amplified:
      // 1e-10 as in test_aba. crba / lagrange: independent algorithms, 1e-9.
      const double tol = std::string(alg) == "aba" ? 1e-10 : 1e-9;
      EXPECT_LT(relDiff(a[k], aba(m, d, s.q[k], s.v[k], s.x[k])), tol) << alg << " state " << k;
    }
  }
}

TEST(Cli, InverseDynamicsInvertsForward) {
  const Model m = readModelJsonFile(kHumanoid);
  const States s = randomStates(m, 4, 4, tmp("id.jsonl"), "a");
  const CliRun r = run("id --model " + kHumanoid + " --states " + tmp("id.jsonl"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto tau = parseOutput(r.out, "tau");
  ASSERT_EQ(tau.size(), 4u);
  Data d(m);
  // RNEA then ABA: two O(n) passes, 1e-10 as in test_aba.
  for (int k = 0; k < 4; ++k) EXPECT_LT(relDiff(aba(m, d, s.q[k], s.v[k], tau[k]), s.x[k]), 1e-10);
}

TEST(Cli, UrdfModelWithFloatingBase) {
  ASSERT_EQ(run("example --name humanoid -o " + tmp("h.urdf")).code, 0);
  const Model native = makeHumanoidTree();
  const Model urdf = readUrdf(tmp("h.urdf"), true);
  const States s = randomStates(urdf, 5, 3, tmp("u.jsonl"), "tau");
  const CliRun r = run("fd --model " + tmp("h.urdf") + " --floating-base --states " + tmp("u.jsonl"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto a = parseOutput(r.out, "a");
  ASSERT_EQ(a.size(), 3u);
  // The URDF chains have the native DOF order and coordinates (no spherical joints), so
  // the native model's ABA at the same numbers is the reference (see test_urdf: 1e-10).
  Data d(native);
  for (int k = 0; k < 3; ++k) EXPECT_LT(relDiff(a[k], aba(native, d, s.q[k], s.v[k], s.x[k])), 1e-10);
  // Without --floating-base the root is welded: 6 fewer velocities, so the states no longer fit.
  expectBadInput("fd --model " + tmp("h.urdf") + " --states " + tmp("u.jsonl"), {"q", "40 entries, expected 33"});
}

TEST(Cli, SimulateWritesCsvWithEnergyAndMomentum) {
  // Pendulum from 1 rad at rest, RK4 at dt = 1 ms for 2 s: global error O(dt^4) ~1e-12,
  // so total energy is conserved to far better than 1e-8 relative.
  writeText(tmp("init.json"), "{\"q\": [1.0], \"v\": [0.0]}");
  CliRun r = run("simulate --model " + kPendulum + " --initial " + tmp("init.json") +
              " --duration 2 --dt 0.001 --integrator rk4 --csv " + tmp("p.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "no progress output when stderr is not a terminal: " << r.err;
  std::istringstream in(readText(tmp("p.csv")));
  std::string header, line, last;
  std::getline(in, header);
  EXPECT_EQ(header, "time,q:hinge,v:hinge,kinetic,potential,energy,h_ang_x,h_ang_y,h_ang_z,h_lin_x,h_lin_y,h_lin_z");
  int rows = 0;
  double e0 = 0.0, emax = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> x;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) x.push_back(std::stod(cell));
    ASSERT_EQ(x.size(), 12u);
    if (rows == 0) e0 = x[5];
    emax = std::max(emax, std::abs(x[5] - e0));
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 2001);
  EXPECT_LT(emax, 1e-8 * std::abs(e0));
  EXPECT_EQ(last.substr(0, 2), "2,");

  // Free-falling humanoid (semi-implicit Euler): linear momentum z = -M g t exactly up to
  // rounding, since gravity is the only external force (1e-9 relative).
  r = run("simulate --model " + kHumanoid + " --duration 0.5 --dt 0.01 --integrator euler --csv " + tmp("h.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = readText(tmp("h.csv"));
  const std::string lastRow = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  std::vector<double> x;
  std::istringstream ls(lastRow);
  std::string cell;
  while (std::getline(ls, cell, ',')) x.push_back(std::stod(cell));
  const Model m = makeHumanoidTree();
  ASSERT_EQ(static_cast<int>(x.size()), 1 + m.nq + m.nv + 3 + 6);
  const double expected = -m.totalMass() * 9.81 * 0.5;
  EXPECT_NEAR(x.back(), expected, 1e-9 * std::abs(expected));
  EXPECT_NEAR(x[0], 0.5, 1e-12);
}

TEST(Cli, BadInputExitsTwoWithOneLine) {
  const std::string P = readText(kPendulum);
  auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string s = P;
    const auto p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    s.replace(p, from.size(), to);
    writeText(tmp(name), s);
    return tmp(name);
  };
  writeText(tmp("ok.jsonl"), "{\"q\": [0.1], \"v\": [0], \"tau\": [0]}\n");
  const std::string st = " --states " + tmp("ok.jsonl");
  // Unknown joint type in the model file.
  expectBadInput("fd --model " + variant("hinge.json", "\"revolute\"", "\"hinge\"") + st, {"joint.type", "hinge", "must be one of"});
  // Malformed JSON (model and states) with line/column.
  expectBadInput("fd --model " + variant("broken.json", "\"bodies\": [", "\"bodies\": [,") + st, {"malformed JSON", "line 5"});
  writeText(tmp("broken.jsonl"), "{\"q\": [0.1], \"v\": [0], \"tau\": [0]}\n{\"q\": [0.1,\n");
  expectBadInput("fd --model " + kPendulum + " --states " + tmp("broken.jsonl"), {"broken.jsonl:2", "malformed JSON"});
  // Wrong vector sizes.
  writeText(tmp("size.jsonl"), "{\"q\": [0.1, 0.2], \"v\": [0], \"tau\": [0]}\n");
  expectBadInput("fd --model " + kPendulum + " --states " + tmp("size.jsonl"), {"size.jsonl:1", "q", "2 entries, expected 1"});
  expectBadInput("fd --model " + variant("com.json", "\"com\": [0.0, 0.0, -1.0]", "\"com\": [0.0, -1.0]") + st,
                 {"bodies[0].com", "array of 3 numbers"});
  // NaN / inf: not JSON numbers; an overflowing literal is rejected as non-finite.
  writeText(tmp("nan.jsonl"), "{\"q\": [NaN], \"v\": [0], \"tau\": [0]}\n");
  expectBadInput("fd --model " + kPendulum + " --states " + tmp("nan.jsonl"), {"nan.jsonl:1", "malformed JSON"});
  writeText(tmp("inf.jsonl"), "{\"q\": [1e999], \"v\": [0], \"tau\": [0]}\n");
  expectBadInput("fd --model " + kPendulum + " --states " + tmp("inf.jsonl"), {"inf.jsonl:1", "1e999"});
  expectBadInput("fd --model " + variant("inf.json", "\"mass\": 1.0", "\"mass\": -1e999") + st, {"finite"});
  // Missing file, unknown option, missing required option, unknown command/choice.
  expectBadInput("fd --model /nonexistent/m.json" + st, {"/nonexistent/m.json", "cannot open"});
  expectBadInput("fd --model " + kPendulum + " --states /nonexistent/s.jsonl", {"--states", "cannot open"});
  expectBadInput("fd --model " + kPendulum + st + " --bogus", {"unknown option --bogus"});
  expectBadInput("fd --model " + kPendulum, {"missing required option --states"});
  expectBadInput("fd --model " + kPendulum + st + " --algorithm rk9", {"--algorithm", "rk9", "aba, crba, lagrange"});
  expectBadInput("frobnicate", {"unknown command"});
  expectBadInput("fd --model " + tmp("ok.jsonl") + st, {".json or .urdf"});
  // Non-positive dt / duration.
  const std::string sim = "simulate --model " + kPendulum + " --csv " + tmp("x.csv");
  expectBadInput(sim + " --duration 1 --dt 0", {"--dt = 0", "(0, 1]"});
  expectBadInput(sim + " --duration -1 --dt 0.01", {"--duration = -1", "(0, 1e+06]"});
  expectBadInput(sim + " --duration 1 --dt abc", {"--dt", "expected a number"});
  expectBadInput(sim + " --duration 1 --dt nan", {"--dt", "finite"});
  expectBadInput(sim + " --duration 0.01 --dt 0.1", {"--dt", "<= --duration"});
  expectBadInput(sim + " --duration 1 --dt 0.01 --integrator verlet", {"--integrator", "euler, rk4"});
}

TEST(Cli, QuaternionToleranceIsOneMicro) {
  const Model m = readModelJsonFile(kHumanoid);
  VecX q = m.neutral(), v = VecX::Zero(m.nv), tau = VecX::Zero(m.nv);
  // Within tolerance (|q| - 1 = 1e-8 < 1e-6): accepted.
  q.segment<4>(3) << 0, 0, 0, 1.0 + 1e-8;
  writeText(tmp("q1.jsonl"), jsonLine("q", q, "v", v, "tau", tau));
  EXPECT_EQ(run("fd --model " + kHumanoid + " --states " + tmp("q1.jsonl")).code, 0);
  // Beyond it (1e-3): rejected, naming the joint and the tolerance.
  q.segment<4>(3) << 0, 0, 0, 1.001;
  writeText(tmp("q2.jsonl"), jsonLine("q", q, "v", v, "tau", tau));
  expectBadInput("fd --model " + kHumanoid + " --states " + tmp("q2.jsonl"), {"q2.jsonl:1", "quaternion", "pelvis_joint", "1e-06"});
}

TEST(Cli, SigintStopsSimulationAndKeepsCompleteRows) {
  const std::string csv = tmp("long.csv");
  std::remove(csv.c_str());
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // A run that would take far longer than the test: ~1e8 steps of the humanoid.
    std::FILE* err = std::freopen(tmp("sigint_err.txt").c_str(), "w", stderr);
    (void)err;
    execl(ANTHRODYN_CLI, ANTHRODYN_CLI, "simulate", "--model", kHumanoid.c_str(), "--duration", "100000", "--dt", "0.001",
          "--integrator", "euler", "--csv", csv.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Whatever path leaves this test (a failed ASSERT included), the 1e5-second child must
  // not outlive it: killed (SIGKILL) and reaped unless it was reaped already.
  struct Reaper {
    pid_t pid;
    bool reaped = false;
    ~Reaper() {
      if (reaped) return;
      kill(pid, SIGKILL);
      int st = 0;
      waitpid(pid, &st, 0);
    }
  } reaper{pid};
  // Wait until rows reach the file (the writer's buffer fills after a few dozen rows).
  bool started = false;
  for (int k = 0; k < 200 && !started; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    started = countLines(readText(csv)) >= 3;
  }
  ASSERT_TRUE(started) << "no CSV rows after 10 s";
  kill(pid, SIGINT);
  // Wait for it to stop, at most 10 s (a child that ignored SIGINT must fail the test, not
  // hang it).
  int status = 0;
  pid_t w = 0;
  for (int k = 0; k < 200 && w == 0; ++k) {
    w = waitpid(pid, &status, WNOHANG);
    if (w == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(w, pid) << "the simulation did not stop within 10 s of SIGINT";
  reaper.reaped = true;
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = readText(tmp("sigint_err.txt"));
  EXPECT_EQ(countLines(err), 1) << err;
  EXPECT_NE(err.find("interrupted at t ="), std::string::npos) << err;
  const std::string text = readText(csv);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');  // flushed to a line boundary
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto commas = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), commas) << "row " << rows;
    ++rows;
  }
  EXPECT_GE(rows, 2);
}

TEST(Cli, HumanAndSceneFiles) {
  CliRun r = run("human --sex female --age 30 --height 1.68 --mass 60 --format json -o " + tmp("f.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const Model h = readModelJsonFile(tmp("f.json"));
  EXPECT_EQ(h.nv, 39);
  // The model's segment masses sum to the body mass (up to the builder's rounding).
  EXPECT_NEAR(h.totalMass(), 60.0, 1e-9 * 60.0);
  HumanParams p;
  p.sex = "female";
  p.age = 30;
  p.height = 1.68;
  p.mass = 60;
  EXPECT_EQ(readText(tmp("f.json")), writeModelJson(buildHuman(p)));

  r = run("human --sex female --age 30 --height 1.68 --mass 60 --format urdf -o " + tmp("f.urdf"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readUrdf(tmp("f.urdf"), true).nv, 39);

  r = run("scene --humans 3 --sex male --height 1.8 --mass 80 --format json -o " + tmp("s.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readModelJsonFile(tmp("s.json")).nv, 3 * 39);

  expectBadInput("human --height -1.7 -o " + tmp("bad.json"), {"height", "-1.7"});
  expectBadInput("human --sex robot -o " + tmp("bad.json"), {"sex", "robot"});
  expectBadInput("human --format obj -o " + tmp("bad.json"), {"--format", "json, urdf"});
  expectBadInput("scene --humans 0 -o " + tmp("bad.json"), {"--humans = 0", "[1, 1000]"});
  expectBadInput("scene --humans 2 --format urdf -o " + tmp("bad.urdf"), {"--format"});
  expectBadInput("human --sex female", {"missing required option -o"});
}

TEST(Cli, ConvertRoundTrip) {
  ASSERT_EQ(run("convert --model " + kHumanoid + " -o " + tmp("c.urdf")).code, 0);
  ASSERT_EQ(run("convert --model " + tmp("c.urdf") + " --floating-base -o " + tmp("c.json")).code, 0);
  EXPECT_EQ(readModelJsonFile(tmp("c.json")).nv, 39);
  expectBadInput("convert --model " + kHumanoid + " --floating-base -o " + tmp("c2.json"), {"--floating-base", ".urdf"});
}

TEST(Cli, ScenarioSimulationWritesTorques) {
  // Astronaut: weightless, zero initial momentum, arms driven, the rest locked. Internal
  // forces cannot change the total momentum: measured ~5e-11 N m s over 0.1 s with RK4
  // at 1 ms; 1e-8 leaves margin while a real leak (e.g. a wrong holding torque) would
  // show up at the scale of the segment momenta (~0.1 N m s).
  CliRun r = run("simulate --scenario astronaut --humans 2 --duration 0.1 --csv " + tmp("astro.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(readText(tmp("astro.csv")));
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> cols;
  {
    std::istringstream hs(header);
    std::string c;
    while (std::getline(hs, c, ',')) cols.push_back(c);
  }
  const int nq = 2 * 40, nv = 2 * 39;
  ASSERT_EQ(static_cast<int>(cols.size()), 1 + nq + nv + 9 + nv);
  const auto hAng = std::find(cols.begin(), cols.end(), "h_ang_x") - cols.begin();
  EXPECT_EQ(cols[1 + nq + nv + 9].substr(0, 7), "tau:h0/");
  int rows = 0;
  double worst = 0.0, tauMax = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> x;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) x.push_back(std::stod(cell));
    ASSERT_EQ(x.size(), cols.size());
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(x[hAng + k]));
    for (size_t k = 1 + nq + nv + 9; k < x.size(); ++k) tauMax = std::max(tauMax, std::abs(x[k]));
    ++rows;
  }
  EXPECT_EQ(rows, 101);
  EXPECT_LT(worst, 1e-8);
  EXPECT_GT(tauMax, 1e-3);  // the driven arms need torques

  r = run("simulate --scenario somersault --algorithm lagrange --duration 0.02 --csv " + tmp("som.csv"));
  EXPECT_EQ(r.code, 0) << r.err;
  expectBadInput("simulate --scenario nope --csv " + tmp("x.csv"), {"--scenario", "nope", "astronaut"});
  expectBadInput("simulate --scenario free --humans 0 --csv " + tmp("x.csv"), {"--humans = 0", "[1, 1000]"});
  expectBadInput("simulate --scenario free --dt 0.5 --csv " + tmp("x.csv"), {"--dt = 0.5", "(0, 0.1]"});
  expectBadInput("simulate --scenario free --model " + kPendulum + " --csv " + tmp("x.csv"), {"--scenario", "--model"});
  expectBadInput("simulate --scenario free --algorithm crba --csv " + tmp("x.csv"), {"--algorithm", "aba, lagrange"});
}

TEST(Cli, SingularModelIsARuntimeFailureNotACrash) {
  // A point mass on its own revolute axis (no inertia about it): ABA divides by D = 0. fd
  // reports it (exit 1, one line); simulate stops at the first non-finite state and keeps
  // the rows so far.
  writeText(tmp("point.urdf"), R"(<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="rod"><inertial><origin xyz="0 0 0.5"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/></joint>
</robot>)");
  writeText(tmp("point.jsonl"), "{\"q\": [0.1], \"v\": [0], \"tau\": [1]}\n");
  CliRun r = run("fd --model " + tmp("point.urdf") + " --states " + tmp("point.jsonl"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(countLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  r = run("simulate --model " + tmp("point.urdf") + " --duration 1 --dt 0.01 --csv " + tmp("point.csv"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
  EXPECT_EQ(countLines(readText(tmp("point.csv"))), 2);  // header + the t = 0 row
  // Lagrange refuses a body without a positive-definite inertia up front: bad input.
  expectBadInput("fd --model " + tmp("point.urdf") + " --states " + tmp("point.jsonl") + " --algorithm lagrange",
                 {"\"rod\"", "positive-definite", "use --algorithm aba or crba"});
}

TEST(Cli, MasslessLeafIsDroppedWithAWarning) {
  // A massless leaf on a moving joint has no dynamics (M is singular there): the import
  // drops it with its DOF, says so on stderr, and the state has no DOF left.
  writeText(tmp("leaf.urdf"), R"(<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="leaf"/>
  <joint name="j" type="continuous"><parent link="base"/><child link="leaf"/><axis xyz="0 1 0"/></joint>
</robot>)");
  writeText(tmp("leaf0.jsonl"), "{\"q\": [], \"v\": [], \"tau\": []}\n");
  CliRun r = run("fd --model " + tmp("leaf.urdf") + " --states " + tmp("leaf0.jsonl"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "{\"a\":[]}\n");
  EXPECT_EQ(countLines(r.err), 1) << r.err;
  for (const char* p : {"warning", "leaf.urdf", "DOFs j", "nv = 0"}) EXPECT_NE(r.err.find(p), std::string::npos) << p << ": " << r.err;
  // A state of the unfolded file no longer fits; the warning says why.
  writeText(tmp("leaf.jsonl"), "{\"q\": [0.1], \"v\": [0], \"tau\": [1]}\n");
  r = run("fd --model " + tmp("leaf.urdf") + " --states " + tmp("leaf.jsonl"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 entries, expected 0"), std::string::npos) << r.err;
}

TEST(Cli, UnfoldableMasslessChainRunsUnderAbaAndLagrangeSaysWhatToUse) {
  // Two revolute joints 0.1 m apart through a massless link: not exactly foldable. ABA
  // and CRBA run it; Lagrange refuses naming the link (exit 2, one line).
  writeText(tmp("offset.urdf"), R"(<robot name="r">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="link0"/>
  <link name="arm"><inertial><origin xyz="0 0 -0.2"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial></link>
  <joint name="pitch" type="continuous"><parent link="base"/><child link="link0"/><axis xyz="0 1 0"/></joint>
  <joint name="roll" type="continuous"><parent link="link0"/><child link="arm"/><origin xyz="0 0 -0.1"/><axis xyz="1 0 0"/></joint>
</robot>)");
  writeText(tmp("offset.jsonl"), "{\"q\": [0.3, -0.2], \"v\": [1, 0.5], \"tau\": [0.1, 0.2]}\n");
  for (const char* alg : {"aba", "crba"}) {
    const CliRun r = run("fd --model " + tmp("offset.urdf") + " --states " + tmp("offset.jsonl") + " --algorithm " + alg);
    EXPECT_EQ(r.code, 0) << alg << ": " << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
  expectBadInput("fd --model " + tmp("offset.urdf") + " --states " + tmp("offset.jsonl") + " --algorithm lagrange",
                 {"body \"link0\"", "mass = 0", "use --algorithm aba or crba"});
}

TEST(Cli, LagrangeEqualsAbaOnTheHumanUrdf) {
  // The human as URDF (34 links: Euler and universal joints as revolute chains through
  // massless links). Import folds the chains back (16 bodies), so the Lagrange method
  // runs it and agrees with ABA, fixed and floating base. The states are made for the
  // UNFOLDED file's layout: folding keeps it.
  ASSERT_EQ(run("human --format urdf -o " + tmp("human.urdf")).code, 0);
  for (bool floating : {false, true}) {
    UrdfReadOptions keep;
    keep.floating_base = floating;
    keep.fold = false;
    const Model unfolded = readUrdf(tmp("human.urdf"), keep);
    const Model folded = readUrdf(tmp("human.urdf"), floating);
    EXPECT_EQ(unfolded.nbodies(), 34);
    EXPECT_EQ(folded.nbodies(), 16);
    EXPECT_EQ(folded.dof_names, unfolded.dof_names);
    const std::string states = tmp(floating ? "hf.jsonl" : "hx.jsonl");
    randomStates(unfolded, floating ? 31 : 32, 8, states, "tau");
    const std::string fb = floating ? " --floating-base" : "";
    std::vector<std::vector<VecX>> a;
    for (const char* alg : {"aba", "lagrange"}) {
      const CliRun r = run("fd --model " + tmp("human.urdf") + fb + " --states " + states + " --algorithm " + alg);
      ASSERT_EQ(r.code, 0) << alg << ": " << r.err;
      EXPECT_TRUE(r.err.empty()) << r.err;
      a.push_back(parseOutput(r.out, "a"));
      ASSERT_EQ(a.back().size(), 8u);
    }
    double worst = 0.0;
    for (int k = 0; k < 8; ++k) worst = std::max(worst, relDiff(a[1][k], a[0][k]));
    EXPECT_LT(worst, 1e-9) << (floating ? "floating" : "fixed");
    std::printf("human URDF%s: fd lagrange vs aba max relative difference %.3g\n", fb.c_str(), worst);
  }
}

TEST(Cli, OddStateLinesAreBadInput) {
  const std::string fd = "fd --model " + kPendulum + " --states ";
  const std::pair<const char*, const char*> cases[] = {
      {"[1, 2, 3]", "expected an object"},
      {"42", "expected an object"},
      {"{\"q\": [0.1], \"v\": [0]}", "tau: missing required field"},
      {"{\"q\": \"zero\", \"v\": [0], \"tau\": [0]}", "q: expected an array"},
      {"{\"q\": [\"a\"], \"v\": [0], \"tau\": [0]}", "q[0]: expected a number"},
      {"{\"q\": [0.1], \"v\": [0], \"tau\": [0], \"x\": 1}", "x: unknown field"},
      {"{\"q\": [0.1], \"v\": [0, 1], \"tau\": [0]}", "v: has 2 entries, expected 1"},
      {"", "no states"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string path = tmp("odd" + std::to_string(k++) + ".jsonl");
    writeText(path, std::string(c.first) + "\n");
    expectBadInput(fd + path, {c.second});
  }
}

TEST(Cli, ProgressOnATerminal) {
  // script(1) gives the command a pseudo-terminal; progress lines ("\rsimulate: t / T s (p%)")
  // must then appear on it.
  if (access("/usr/bin/script", X_OK) != 0) GTEST_SKIP() << "no /usr/bin/script";
  const std::string cmd = "/usr/bin/script -qec \"" + std::string(ANTHRODYN_CLI) + " simulate --model " + kPendulum +
                          " --duration 0.1 --dt 0.001 --csv " + tmp("tty.csv") + "\" /dev/null > " + tmp("tty.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string out = readText(tmp("tty.txt"));
  EXPECT_NE(out.find("simulate: "), std::string::npos) << out;
  EXPECT_NE(out.find("%)"), std::string::npos) << out;
}

TEST(Cli, HumanPopulations) {
  CliRun r = run("human --population korean --sex female --height 1.6 --mass 55 -o " + tmp("k.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readModelJsonFile(tmp("k.json")).nv, 39);
  expectBadInput("human --population martian -o " + tmp("m.json"), {"population", "martian"});
  expectBadInput("human --age abc -o " + tmp("m.json"), {"--age", "expected a number"});
}

TEST(Cli, SimulateAlgorithmsAgree) {
  // The same free fall of the humanoid (from a tilted, spinning start) with ABA, CRBA and
  // Lagrange forward dynamics under RK4: each evaluation agrees to ~1e-12 relative, 50
  // steps of a smooth flow keep the final rows within 1e-8 relative.
  const Model m = makeHumanoidTree();
  std::mt19937 rng(12);
  const VecX q = m.randomConfiguration(rng), v = test::randomVector(rng, m.nv, 0.5);
  nlohmann::json init;
  init["q"] = std::vector<double>(q.data(), q.data() + q.size());
  init["v"] = std::vector<double>(v.data(), v.data() + v.size());
  writeText(tmp("init_h.json"), init.dump());
  std::vector<VecX> last;
  for (const char* alg : {"aba", "crba", "lagrange"}) {
    const CliRun r = run("simulate --model " + kHumanoid + " --initial " + tmp("init_h.json") +
                         " --duration 0.05 --dt 0.001 --algorithm " + alg + " --csv " + tmp(std::string("alg_") + alg + ".csv"));
    ASSERT_EQ(r.code, 0) << alg << ": " << r.err;
    const std::string csv = readText(tmp(std::string("alg_") + alg + ".csv"));
    const std::string row = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
    std::vector<double> x;
    std::istringstream ls(row);
    std::string cell;
    while (std::getline(ls, cell, ',')) x.push_back(std::stod(cell));
    last.push_back(Eigen::Map<const VecX>(x.data(), static_cast<Eigen::Index>(x.size())));
  }
  EXPECT_LT(relDiff(last[0], last[1]), 1e-8);
  EXPECT_LT(relDiff(last[0], last[2]), 1e-8);
}

// anthrodyn mocap: a real clip (CMU walk) gives a CSV with one row per frame used and a
// header naming the DOF torques; the root residual's vertical force averages near body
// weight on a walk (the ground carries the body), which a broken pipeline would miss.
TEST(CliMocap, WalkClipGivesTorquesCsv) {
  const std::string csv = tmp("walk.csv");
  const CliRun r = run("mocap " + test::sourcePath("data/mocap/cmu_02_01_walk.bvh") +
                       " --height 1.75 --mass 70 --csv " + csv);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = readText(csv);
  ASSERT_FALSE(text.empty());
  const std::string header = text.substr(0, text.find('\n'));
  EXPECT_NE(header.find("r_knee_flexion"), std::string::npos) << header;
  EXPECT_GT(countLines(text), 300);  // 344 frames, minus trimmed end frames
  EXPECT_NE(r.err.find("unit"), std::string::npos) << r.err;  // the summary says which unit was used
  // The whole external force's vertical part (ext_Fz_N: the feet's reactions plus what is left
  // at the pelvis) over the interior frames: on a walk the body's vertical momentum starts and
  // ends about the same, so its mean is body weight (70 kg x 9.81 m/s^2) up to the change of
  // vertical CoM velocity over the clip.
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  auto column = [&](const std::string& name) {
    std::istringstream h(line);
    std::string cell;
    for (int c = 0; std::getline(h, cell, ','); ++c)
      if (cell == name) return c;
    return -1;
  };
  const int c_fz = column("ext_Fz_N"), c_in = column("interior");
  ASSERT_GE(c_fz, 0) << header;
  ASSERT_GE(c_in, 0) << header;
  double sum = 0.0;
  int n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_GT(static_cast<int>(cells.size()), std::max(c_fz, c_in));
    if (std::stod(cells[c_in]) != 1.0) continue;
    sum += std::stod(cells[c_fz]);
    ++n;
  }
  ASSERT_GT(n, 250);
  const double W = 70.0 * 9.81, mean = sum / n;
  std::printf("mocap walk: mean external Fz over %d interior frames = %.4f body weight\n", n, mean / W);
  EXPECT_NEAR(mean / W, 1.0, 0.05);
  // ground reactions: per-foot columns, normalised torques; the summary's contact, residual
  // and the per-joint peaks in N m/kg
  for (const char* c : {"r_foot_Fz_N", "l_foot_cop_x_m", "r_foot_contact", "tau_r_ankle_dorsiflexion_per_kg", "ext_Fz_N"})
    EXPECT_NE(header.find(c), std::string::npos) << c;
  for (const char* c : {"segment map from the skeleton: pelvis Hips", "foot contact: r", "residual left at the pelvis",
                        "joint torque peaks per kg of body mass", "r_ankle_dorsiflexion", "N m/kg"})
    EXPECT_NE(r.err.find(c), std::string::npos) << c << "\n" << r.err;
}

TEST(CliMocap, HelpNamesTheCsvColumnsOnce) {
  const CliRun r = run("mocap --help");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("usage: anthrodyn mocap FILE.bvh --csv OUT [options]\n"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("anthrodyn mocap anthrodyn mocap"), std::string::npos) << r.out;
  for (const char* c : {"--map FILE", "--plates FILE", "--plates-unit", "--plate-offset", "--plate-feet", "CSV columns:",
                        "tau_<dof>_per_kg", "{r,l}_foot_cop_{x,y,z}_m", "root_{Fx,Fy,Fz}_N", "ext_{Fx,Fy,Fz}_N"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c << "\n" << r.out;
}

namespace {

/// A Biovision-named skeleton (LeftHip/LeftKnee/LeftAnkle, Chest/Chest2, LeftCollar/
/// LeftShoulder/LeftElbow/LeftWrist), cm, standing, two frames; without the right arm when
/// `right_arm` is false.
std::string biovisionBvh(bool right_arm) {
  std::ostringstream o;
  o << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 93 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  for (const char* side : {"Left", "Right"}) {
    const double x = side[0] == 'L' ? 9 : -9;
    o << " JOINT " << side << "Hip\n {\n  OFFSET " << x << " 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "  JOINT " << side << "Knee\n  {\n   OFFSET 0 -42 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "   JOINT " << side << "Ankle\n   {\n    OFFSET 0 -44 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "    End Site\n    {\n     OFFSET 0 -7 20\n    }\n   }\n  }\n }\n";
  }
  o << " JOINT Chest\n {\n  OFFSET 0 15 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
    << "  JOINT Chest2\n  {\n   OFFSET 0 20 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
    << "   JOINT Neck\n   {\n    OFFSET 0 23 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    << "    JOINT Head\n    {\n     OFFSET 0 10 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n"
    << "     End Site\n     {\n      OFFSET 0 14 0\n     }\n    }\n   }\n";
  for (const char* side : {"Left", "Right"}) {
    if (side[0] == 'R' && !right_arm) continue;
    const double x = side[0] == 'L' ? 1 : -1;
    o << "   JOINT " << side << "Collar\n   {\n    OFFSET " << 2 * x << " 20 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "    JOINT " << side << "Shoulder\n    {\n     OFFSET " << 18 * x << " 0 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "     JOINT " << side << "Elbow\n     {\n      OFFSET 0 -29 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "      JOINT " << side << "Wrist\n      {\n       OFFSET 0 -26 0\n       CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << "       End Site\n       {\n        OFFSET 0 -18 0\n       }\n      }\n     }\n    }\n   }\n";
  }
  o << "  }\n }\n}\nMOTION\nFrames: 40\nFrame Time: 0.0083333\n";
  const int channels = 6 + 3 * (right_arm ? 18 : 14);
  for (int f = 0; f < 40; ++f) {
    for (int c = 0; c < channels; ++c) o << (c ? " " : "") << (c == 1 ? 93.0 : 0.0);
    o << "\n";
  }
  return o.str();
}

}  // namespace

TEST(CliMocap, AnyHumanoidNamingAndTheMapFile) {
  // Biovision's names map from the skeleton (the issue's example); a skeleton it cannot
  // map names what it found and the --map option; a complete --map makes it go.
  writeText(tmp("bio.bvh"), biovisionBvh(true));
  CliRun r = run("mocap " + tmp("bio.bvh") + " --csv " + tmp("bio.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("legs LeftHip>LeftKnee>LeftAnkle"), std::string::npos) << r.err;
  writeText(tmp("onearm.bvh"), biovisionBvh(false));
  expectBadInput("mocap " + tmp("onearm.bvh") + " --csv " + tmp("x.csv"),
                 {"expected exactly two arms", "Found: legs from LeftHip and RightHip", "1 arm branch(es) LeftCollar",
                  "--map FILE.json", "the file's joints: Hips, LeftHip"});
  writeText(tmp("onearm.json"), R"({"pelvis": "Hips", "middle_trunk": "Chest", "upper_trunk": "Chest2", "head": "Head",
    "l_upper_arm": "LeftShoulder", "l_forearm": "LeftElbow", "l_hand": "LeftWrist",
    "r_upper_arm": "Chest2", "r_forearm": "Chest2", "r_hand": "Chest2",
    "l_thigh": "LeftHip", "l_shank": "LeftKnee", "l_foot": "LeftAnkle",
    "r_thigh": "RightHip", "r_shank": "RightKnee", "r_foot": "RightAnkle"})");
  r = run("mocap " + tmp("onearm.bvh") + " --map " + tmp("onearm.json") + " --csv " + tmp("x.csv"));
  EXPECT_NE(r.err.find("zero-length bone for segment r_upper_arm"), std::string::npos) << r.err;  // the map is taken as given
  // map file errors
  writeText(tmp("m1.json"), R"({"head": "Neck", "r_uperarm": "RightShoulder"})");
  expectBadInput("mocap " + tmp("bio.bvh") + " --map " + tmp("m1.json") + " --csv " + tmp("x.csv"),
                 {"m1.json: unknown segment \"r_uperarm\": expected one of pelvis"});
  writeText(tmp("m2.json"), R"({"head": "Noggin"})");
  expectBadInput("mocap " + tmp("bio.bvh") + " --map " + tmp("m2.json") + " --csv " + tmp("x.csv"),
                 {"m2.json: segment head -> \"Noggin\": no such joint in the BVH", "its joints: Hips"});
  writeText(tmp("m3.json"), "{\"head\": \"Neck\",\n \"pelvis\" }");
  expectBadInput("mocap " + tmp("bio.bvh") + " --map " + tmp("m3.json") + " --csv " + tmp("x.csv"),
                 {"m3.json: line 2, column", "malformed JSON"});
  expectBadInput("mocap " + tmp("bio.bvh") + " --map " + tmp("none.json") + " --csv " + tmp("x.csv"), {"none.json", "cannot open"});
  // a partial map that overrides one segment
  writeText(tmp("m4.json"), R"({"head": "Neck"})");
  r = run("mocap " + tmp("bio.bvh") + " --map " + tmp("m4.json") + " --csv " + tmp("x.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 segment(s) given"), std::string::npos) << r.err;
}

TEST(CliMocap, ForcePlates) {
  const std::string walk = test::sourcePath("data/mocap/sfu_0005_Walking001.bvh");
  const std::string labels = "time\tground_force_vx\tground_force_vy\tground_force_vz\tground_force_px\tground_force_py\t"
                             "ground_force_pz\n";
  // An unloaded plate over the whole clip: read, reported, and the estimate stays.
  std::string mot = "grf.mot\nendheader\n" + labels;
  for (int k = 0; k <= 300; ++k) mot += std::to_string(0.01 * k) + "\t0\t0\t0\t0\t0\t0\n";
  writeText(tmp("empty.mot"), mot);
  CliRun r = run("mocap " + walk + " --plates " + tmp("empty.mot") + " --csv " + tmp("p.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("force plates: " + tmp("empty.mot") + " (1 plate(s), 301 samples"), std::string::npos) << r.err;
  // Bad plate files and options, each on one line naming file and line.
  writeText(tmp("nocol.mot"), "grf.mot\nendheader\ntime\tground_force_vx\tground_force_vy\tground_force_px\tground_force_py\t"
                              "ground_force_pz\n0\t0\t0\t0\t0\t0\n");
  expectBadInput("mocap " + walk + " --plates " + tmp("nocol.mot") + " --csv " + tmp("x.csv"),
                 {"nocol.mot: line 3: plate \"ground\": no column ground_force_vz"});
  writeText(tmp("unsorted.mot"), "grf.mot\nendheader\n" + labels + "0.1\t0\t0\t0\t0\t0\t0\n0.05\t0\t0\t0\t0\t0\t0\n");
  expectBadInput("mocap " + walk + " --plates " + tmp("unsorted.mot") + " --csv " + tmp("x.csv"),
                 {"unsorted.mot: line 5: time 0.05 is not after the previous row's 0.1 (line 4)"});
  writeText(tmp("nan.csv"), "time,Fx,Fy,Fz,COPx,COPy,COPz\n0,0,0,0,0,0,0\n0.1,0,NaN,0,0,0,0\n");
  expectBadInput("mocap " + walk + " --plates " + tmp("nan.csv") + " --csv " + tmp("x.csv"),
                 {"nan.csv: line 3: column 3 (Fy) = NaN: expected a finite number"});
  expectBadInput("mocap " + walk + " --plates " + tmp("empty.mot") + " --plate-feet ground=x --csv " + tmp("x.csv"),
                 {"--plate-feet", "PLATE=r"});
  expectBadInput("mocap " + walk + " --plates " + tmp("empty.mot") + " --plate-feet grund=r --csv " + tmp("x.csv"),
                 {"plate \"grund\" (given a foot): no such plate; the plates are ground"});
  expectBadInput("mocap " + walk + " --plate-offset 0.2 --csv " + tmp("x.csv"), {"--plate-offset", "needs --plates"});
  expectBadInput("mocap " + walk + " --plates " + tmp("empty.mot") + " --plates-unit km --csv " + tmp("x.csv"),
                 {"--plates-unit"});
}

// --cutoff sets the Savitzky-Golay cut-off (the summary reports the one realised by the window).
TEST(CliMocap, CutoffOptionSetsTheFilter) {
  auto cutoff = [](const std::string& err) {
    const size_t at = err.find("cut-off ");
    return at == std::string::npos ? -1.0 : std::stod(err.substr(at + 8));
  };
  const std::string walk = test::sourcePath("data/mocap/sfu_0005_Walking001.bvh");
  CliRun r = run("mocap " + walk + " --cutoff 6 --csv " + tmp("c6.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(cutoff(r.err), 6.0, 0.6) << r.err;
  r = run("mocap " + walk + " --csv " + tmp("c8.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(cutoff(r.err), 8.0, 0.8) << r.err;  // the default
  EXPECT_NE(run("mocap --help").out.find("--cutoff HZ"), std::string::npos);
}

TEST(CliMocap, BadInputs) {
  expectBadInput("mocap --csv " + tmp("x.csv"), {"BVH"});
  expectBadInput("mocap " + tmp("missing.bvh") + " --csv " + tmp("x.csv"), {"missing.bvh"});
  writeText(tmp("bad.bvh"), "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n");
  expectBadInput("mocap " + tmp("bad.bvh") + " --csv " + tmp("x.csv"), {"line 4"});
  expectBadInput("mocap " + test::sourcePath("data/mocap/cmu_02_01_walk.bvh") + " --height -1 --csv " + tmp("x.csv"),
                 {"height"});
  expectBadInput("mocap " + test::sourcePath("data/mocap/cmu_02_01_walk.bvh") + " --unit furlong --csv " + tmp("x.csv"),
                 {"--unit"});
  expectBadInput("mocap " + test::sourcePath("data/mocap/cmu_02_01_walk.bvh") + " --cutoff 0.5 --csv " + tmp("x.csv"),
                 {"--cutoff", "[1, 30]"});
  expectBadInput("mocap " + test::sourcePath("data/mocap/cmu_02_01_walk.bvh") + " --cutoff fast --csv " + tmp("x.csv"),
                 {"--cutoff", "expected a number"});
}

TEST(Cli, StandScenarioWritesFootLoadsAndChecksContactOptions) {
  // Quiet standing on the compliant ground: per-foot force and CoP columns, the two feet
  // together carry the body weight (docs/contact.md; 0.6 s: the landing has settled).
  // The header's columns and the last row's values of a CSV file.
  auto readLast = [](const std::string& text, std::vector<std::string>& cols, std::vector<double>& x) {
    std::istringstream in(text);
    std::string header, line, last;
    std::getline(in, header);
    cols.clear();
    x.clear();
    std::istringstream hs(header);
    std::string c;
    while (std::getline(hs, c, ',')) cols.push_back(c);
    while (std::getline(in, line)) last = line;
    std::istringstream ls(last);
    while (std::getline(ls, c, ',')) x.push_back(std::stod(c));
  };
  CliRun r = run("simulate --scenario stand --duration 0.6 --every 100 --csv " + tmp("stand.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> cols;
  std::vector<double> x;
  readLast(readText(tmp("stand.csv")), cols, x);
  for (const char* c : {"r_foot:fx", "r_foot:fz", "r_foot:cop_x", "l_foot:cop_z", "l_foot:fz"})
    EXPECT_NE(std::find(cols.begin(), cols.end(), c), cols.end()) << c;
  ASSERT_EQ(x.size(), cols.size());
  auto col = [&](const char* n) { return x[std::find(cols.begin(), cols.end(), n) - cols.begin()]; };
  const double weight = buildHuman(HumanParams()).totalMass() * 9.81;
  EXPECT_NEAR((col("r_foot:fz") + col("l_foot:fz")) / weight, 1.0, 1e-2);
  EXPECT_NEAR(col("r_foot:cop_z"), 0.0, 1e-12);
  EXPECT_LT(col("r_foot:cop_y"), 0.0);  // the right foot is on the right (-y)
  EXPECT_GT(col("l_foot:cop_y"), 0.0);
  // No foot columns without the ground; contact options are checked and scenario-only.
  r = run("simulate --scenario stand --ground off --duration 0.01 --csv " + tmp("noground.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readText(tmp("noground.csv")).find("r_foot:fz"), std::string::npos);
  expectBadInput("simulate --scenario stand --friction -1 --csv " + tmp("x.csv"), {"--friction", "[0, 10]"});
  expectBadInput("simulate --scenario stand --stiffness 0 --csv " + tmp("x.csv"), {"--stiffness", "(0, "});
  expectBadInput("simulate --scenario stand --ground maybe --csv " + tmp("x.csv"), {"--ground", "on"});
  expectBadInput("simulate --scenario stand --contact-model soft --csv " + tmp("x.csv"), {"--contact-model", "rigid"});
  expectBadInput("simulate --scenario stand --restitution 1.5 --csv " + tmp("x.csv"), {"--restitution", "[0, 1]"});
  expectBadInput("simulate --scenario stand --pgs-iterations 0 --csv " + tmp("x.csv"), {"--pgs-iterations"});
  expectBadInput("simulate --scenario stand --slop -1 --csv " + tmp("x.csv"), {"--slop", "[0, 0.01]"});
  // The rigid model: the same foot columns; the ground carries the weight.
  r = run("simulate --scenario stand --contact-model rigid --duration 0.3 --every 100 --csv " + tmp("rigid.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  readLast(readText(tmp("rigid.csv")), cols, x);
  ASSERT_EQ(x.size(), cols.size());
  EXPECT_NEAR((col("r_foot:fz") + col("l_foot:fz")) / weight, 1.0, 1e-2);
  expectBadInput("simulate --model " + kPendulum + " --duration 1 --dt 0.1 --friction 0.5 --csv " + tmp("x.csv"),
                 {"--friction", "--scenario"});
  r = run("simulate --help");
  EXPECT_NE(r.out.find("<foot>:cop_x"), std::string::npos);
}

TEST(Cli, ContactsCsvHasEveryContactAndTheStandRowsCarryTheWeight) {
  // --contacts-csv: one row per contact per written step (docs/contact.md "CLI"). For `stand`
  // the ground rows of the last step (0.6 s) carry the body weight (1 %), each foot's rows sum to that step's
  // <foot>:fx..fz columns of the main CSV, and every row is a contact of the conventions: a
  // unit normal, fn >= 0, friction perpendicular to the normal and inside the cone.
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    return cells;
  };
  const double weight = buildHuman(HumanParams()).totalMass() * 9.81, mu = 0.8;  // the ground's default friction
  for (const char* model : {"compliant", "rigid"}) {
    SCOPED_TRACE(model);
    const std::string main_csv = tmp(std::string("cmain_") + model + ".csv"), cc = tmp(std::string("cc_") + model + ".csv");
    const CliRun r = run(std::string("simulate --scenario stand --contact-model ") + model +
                         " --duration 0.6 --every 100 --csv " + main_csv + " --contacts-csv " + cc);
    ASSERT_EQ(r.code, 0) << r.err;
    // The main CSV: the per-foot vertical force of each written step, by time.
    std::map<std::string, Vec3> foot_force;  // "<time>/<foot>"
    std::vector<std::string> times;
    {
      std::istringstream in(readText(main_csv));
      std::string line;
      std::getline(in, line);
      const std::vector<std::string> cols = split(line);
      auto col = [&](const std::string& n) { return std::find(cols.begin(), cols.end(), n) - cols.begin(); };
      while (std::getline(in, line)) {
        const std::vector<std::string> x = split(line);
        ASSERT_EQ(x.size(), cols.size()) << "row " << times.size();  // t = 0 too (it lacked the foot columns)
        times.push_back(x[0]);
        for (const char* f : {"r_foot", "l_foot"})
          foot_force[x[0] + "/" + f] = Vec3(std::stod(x[col(std::string(f) + ":fx")]), std::stod(x[col(std::string(f) + ":fy")]),
                                            std::stod(x[col(std::string(f) + ":fz")]));
      }
    }
    ASSERT_EQ(times.size(), 7u);  // t = 0, 0.1, ..., 0.6
    // The contacts file.
    std::istringstream in(readText(cc));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time,index,body,other,px,py,pz,nx,ny,nz,fn,ftx,fty,ftz");
    std::map<std::string, Vec3> ground_total, foot_sum;
    std::map<std::string, int> count;
    int rows = 0;
    while (std::getline(in, line)) {
      const std::vector<std::string> x = split(line);
      ASSERT_EQ(x.size(), 14u) << line;
      ++rows;
      EXPECT_NE(std::find(times.begin(), times.end(), x[0]), times.end()) << "a row at a time the main CSV has not: " << line;
      EXPECT_EQ(std::stoi(x[1]), count[x[0]]++) << "indices count from 0 per step: " << line;
      const Vec3 p(std::stod(x[4]), std::stod(x[5]), std::stod(x[6])), n(std::stod(x[7]), std::stod(x[8]), std::stod(x[9]));
      const double fn = std::stod(x[10]);
      const Vec3 ft(std::stod(x[11]), std::stod(x[12]), std::stod(x[13]));
      EXPECT_NEAR(n.norm(), 1.0, 1e-12) << line;
      EXPECT_GE(fn, 0.0) << line;
      EXPECT_LT(std::abs(ft.dot(n)), 1e-9 * (1.0 + fn)) << line;
      EXPECT_LE(ft.norm(), mu * fn * (1.0 + 1e-9) + 1e-12) << line;
      EXPECT_TRUE(p.allFinite());
      if (x[3] == "ground") {
        EXPECT_NEAR(p.z(), 0.0, 1e-2) << line;  // on the ground plane z = 0 (midway to the deepest point)
        // (an Eigen vector default-constructs uninitialised: start the sums at zero)
        ground_total.try_emplace(x[0], Vec3::Zero()).first->second += fn * n + ft;
        if (x[2] == "r_foot" || x[2] == "l_foot")
          foot_sum.try_emplace(x[0] + "/" + x[2], Vec3::Zero()).first->second += fn * n + ft;
      }
    }
    EXPECT_GE(rows, 6 * 6);  // six steps after t = 0, the foot spheres of both feet down
    for (size_t k = 1; k < times.size(); ++k) {
      const std::string& t = times[k];
      EXPECT_GE(count[t], 6) << t;
      ASSERT_TRUE(ground_total.count(t)) << t;
      for (const char* f : {"r_foot", "l_foot"}) {
        const std::string key = t + "/" + f;
        ASSERT_TRUE(foot_sum.count(key)) << key;
        EXPECT_LT((foot_sum.at(key) - foot_force.at(key)).norm(), 1e-9 * weight) << key;
      }
    }
    // The weight: at 0.6 s, when the compliant landing has settled (as the foot-column test).
    EXPECT_NEAR(ground_total.at(times.back()).z() / weight, 1.0, 1e-2);
  }
  // Bad input: exit 2, one line naming the option, nothing simulated.
  expectBadInput("simulate --scenario stand --duration 0.01 --csv " + tmp("x.csv") + " --contacts-csv " +
                     tmp("no_such_dir/c.csv"),
                 {"--contacts-csv", "no_such_dir/c.csv", "cannot open"});
  expectBadInput("simulate --scenario stand --duration 0.01 --csv " + tmp("x.csv") + " --contacts-csv " + tmp("x.csv"),
                 {"--contacts-csv", "--csv"});
  expectBadInput("simulate --scenario stand --duration 0.01 --csv " + tmp("x.csv") + " --contacts-csv", {"--contacts-csv"});
  expectBadInput("simulate --model " + kPendulum + " --duration 1 --dt 0.1 --csv " + tmp("x.csv") + " --contacts-csv " +
                     tmp("c.csv"),
                 {"--contacts-csv", "--scenario"});
  const CliRun h = run("simulate --help");
  EXPECT_NE(h.out.find("--contacts-csv"), std::string::npos);
  EXPECT_NE(h.out.find("ftx,fty,ftz"), std::string::npos);
}
