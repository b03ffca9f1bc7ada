// The replay page's data (learn/replay.h): base64 against RFC 4648's vectors; poses that keep
// each joint's offset from its parent whatever the angles (the URDF child frame is the joint
// frame); contact changes kept at the tick they happen however the frames are thinned; nothing in
// the data can close the page's <script>; and a CSV of a run replays the run it came from.
#include "learn/replay.h"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "gait/trot_sim.h"
#include "lib/random.h"
#include "test/plant/test_util.h"

namespace gaitlab {
namespace {

using test_util::Hyq;

std::vector<float> Floats(const std::string& b64) {
  static const std::string k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  unsigned acc = 0;
  int bits = 0;
  for (char c : b64) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<unsigned>(k.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

// The JSON the page carries.
Json PageData(const std::string& page) {
  const std::string open = "<script id=\"gaitlab-data\" type=\"application/json\">";
  const size_t a = page.find(open);
  EXPECT_NE(a, std::string::npos);
  const size_t b = page.find("</script>", a);
  return Json::parse(page.substr(a + open.size(), b - a - open.size()));
}

TEST(Replay, Base64MatchesRfc4648) {
  const std::pair<const char*, const char*> v[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                   {"foo", "Zm9v"},  {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                   {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : v) EXPECT_EQ(Base64(in, std::strlen(in)), out) << in;
}

TEST(Replay, PosesKeepTheJointOffsetsAndContactChangesAreExact) {
  if (!ReplayPagesAvailable()) GTEST_SKIP() << "this build has no three.js";
  const auto model = Hyq();
  PlantParams params;
  Plant plant(model, params);
  const int nj = plant.NumJoints();
  ReplayOptions ro;
  ro.frame_rate = 50;
  ReplayRecorder rec(model, params, 1.0, ro);
  RandomStream rng(7, 1);
  const double t_touch = 0.3137;  // between display frames
  for (int i = 0; i <= 1000; ++i) {
    ReplayTick k;
    k.t = i * 1e-3;
    k.X_GB = SimTK::Transform(SimTK::Rotation(SimTK::BodyRotationSequence, 0.3 * k.t, SimTK::ZAxis, 0.1, SimTK::YAxis,
                                              -0.05, SimTK::XAxis),
                              SimTK::Vec3(k.t, 0.1, 0.6));
    k.q.resize(nj);
    for (int j = 0; j < nj; ++j) k.q[j] = -0.8 + 1.6 * rng.Uniform();
    k.tau.resize(nj);
    k.tau = 0;
    k.contact = {true, k.t < t_touch, true, true};
    rec.Add(k);
  }
  const Json d = PageData(rec.Page());
  const int nf = d["frames"]["n"], nb = d["bodies"];
  EXPECT_EQ(nf, 51);  // 0, 20 ms, ..., 1 s
  const std::vector<float> pose = Floats(d["frames"]["pose"]), t = Floats(d["frames"]["t"]);
  ASSERT_EQ(pose.size(), size_t(nf) * nb * 7);
  for (int f = 0; f < nf; ++f) {
    EXPECT_NEAR(t[f], 0.02 * f, 1e-6);
    EXPECT_NEAR(pose[f * nb * 7], t[f], 1e-6);  // the base went where the tick said
    for (int b = 1; b < nb; ++b) {
      const int p = model->bodies[b].parent;
      const float* P = &pose[(f * nb + p) * 7];
      const float* B = &pose[(f * nb + b) * 7];
      const SimTK::Rotation R_GP(SimTK::Quaternion(P[3], P[4], P[5], P[6]));
      const SimTK::Vec3 expect = SimTK::Vec3(P[0], P[1], P[2]) + R_GP * model->bodies[b].X_PJ.p();
      EXPECT_NEAR((SimTK::Vec3(B[0], B[1], B[2]) - expect).norm(), 0, 2e-6) << "body " << b << " frame " << f;
    }
  }
  // Events: the four feet down at the start, RF up at its tick.
  const Json& ev = d["events"];
  ASSERT_EQ(ev.size(), 5u);
  EXPECT_EQ(ev[4][1], 1);
  EXPECT_EQ(ev[4][2], 0);
  EXPECT_NEAR(ev[4][0].get<double>(), std::ceil(t_touch * 1000) / 1000, 1e-12);
}

TEST(Replay, NothingInTheDataClosesTheScript) {
  if (!ReplayPagesAvailable()) GTEST_SKIP() << "this build has no three.js";
  const auto model = Hyq();
  PlantParams params;
  ReplayRecorder rec(model, params, 0.1);
  Plant plant(model, params);
  ReplayTick k;
  k.q = plant.JointPositions();
  k.tau = k.q;
  k.X_GB = SimTK::Transform(SimTK::Vec3(0, 0, 0.6));
  rec.Add(k);
  const std::string evil = "</script><script>alert(1)</script>";
  rec.SetText(evil, Json{{"note", evil}});
  const std::string page = rec.Page();
  size_t closes = 0;
  for (size_t at = page.find("</script"); at != std::string::npos; at = page.find("</script", at + 1)) ++closes;
  EXPECT_EQ(closes, 3u);  // the libraries', the data's and the page script's own
  EXPECT_EQ(PageData(page)["summary"]["note"], evil);  // and the text survives as written
}

TEST(Replay, ACsvOfARunReplaysThatRun) {
  if (!ReplayPagesAvailable()) GTEST_SKIP() << "this build has no three.js";
  const auto model = Hyq();
  const PlantParams params;
  const auto dir = std::filesystem::temp_directory_path() / ("gaitlab_replay_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  TrotRunOptions run;
  run.duration = 2;
  run.settle_time = 1;
  run.csv_path = (dir / "run.csv").string();
  ReplayRecorder live(model, params, run.duration);
  RunTrot(model, params, DefaultTrotPolicy(*model, Legs(*model), 1.0), TrotParams(), run,
          live.Observer());
  ReplayRecorder replayed(model, params, run.duration);
  RecordCsv(run.csv_path, *model, &replayed);
  const Json a = PageData(live.Page()), b = PageData(replayed.Page());
  ASSERT_EQ(a["frames"]["n"], b["frames"]["n"]);
  const std::vector<float> pa = Floats(a["frames"]["pose"]), pb = Floats(b["frames"]["pose"]);
  ASSERT_EQ(pa.size(), pb.size());
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, double(std::abs(pa[i] - pb[i])));
  EXPECT_LT(worst, 2e-4);  // the CSV keeps 6 significant digits
  const std::vector<float> fa = Floats(a["frames"]["feet"]), fb = Floats(b["frames"]["feet"]);
  for (size_t i = 0; i < fa.size(); ++i) EXPECT_NEAR(fa[i], fb[i], 5e-4);
  // Touch-downs and lift-offs: the same legs, within a tick (the CSV's contact is force > 0).
  const Json &ea = a["events"], &eb = b["events"];
  EXPECT_GT(ea.size(), 8u);
  EXPECT_NEAR(double(ea.size()), double(eb.size()), 2);
  for (const Json& e : eb) {
    bool found = false;
    for (const Json& f : ea)
      found = found || (f[1] == e[1] && f[2] == e[2] && std::abs(f[0].get<double>() - e[0].get<double>()) < 2.5e-3);
    EXPECT_TRUE(found) << e.dump();
  }
  std::filesystem::remove_all(dir);
}

TEST(Replay, ABadCsvIsOneErrorNamingTheFileAndLine) {
  const auto model = Hyq();
  const PlantParams params;
  ReplayRecorder rec(model, params, 1);
  const auto path = std::filesystem::temp_directory_path() / ("gaitlab_replay_bad_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(path) << "t,x,y\n0,1,2\n";
  try {
    RecordCsv(path.string(), *model, &rec);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'z'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace gaitlab
