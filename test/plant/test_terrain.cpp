// The height-field ground (plant/terrain.h) against closed forms: gradients against finite
// differences, the roughness's RMS height and slope against its spectrum, the bicubic map exact
// on planes and at its samples, a sled resting on a tilted height field sunk by Hertz along the
// normal, and height fields of the plane giving the plane's motion to round-off.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "lib/random.h"
#include "plant/plant.h"
#include "plant/scenarios.h"
#include "plant/terrain.h"
#include "test/expect_error.h"
#include "test/plant/test_util.h"

#ifdef GAITLAB_HAVE_PNG
#include <png.h>
#endif

namespace gaitlab {
namespace {

using SimTK::Vec3;
using test_util::kGravity;

constexpr double kPi = 3.14159265358979323846;

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("gaitlab_terrain_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A CSV map of z(x, y) on nx x ny samples from (x0, y0), spacing cell.
template <class F>
std::string WriteMap(const std::string& name, int nx, int ny, double x0, double y0, double cell, F z) {
  const std::string path = TempPath(name);
  std::ofstream o(path);
  o.precision(17);
  o << "# heights in m, rows along +y\n";
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) o << (c ? "," : "") << z(x0 + c * cell, y0 + r * cell);
    o << "\n";
  }
  return path;
}

GroundParams MapGround(const std::string& path, double x0, double y0, double cell) {
  GroundParams g;
  g.type = "map";
  g.map = path;
  g.map_x = x0;
  g.map_y = y0;
  g.cell = cell;
  return g;
}

TEST(Terrain, GradientsAreTheDerivativesOfTheHeight) {
  std::vector<GroundParams> grounds;
  GroundParams g;
  g.slope = 0.1;
  g.type = "step";
  g.step_height = 0.07;
  grounds.push_back(g);
  g.type = "stairs";
  g.step_height = -0.04;
  grounds.push_back(g);
  g.type = "rough";
  g.amplitude = 0.03;
  g.wavelength = 0.4;
  grounds.push_back(g);
  const double cell = 0.05;
  grounds.push_back(MapGround(WriteMap("smooth.csv", 60, 40, -1.0, -1.0, cell,
                                       [](double x, double y) { return 0.05 * std::sin(3 * x) * std::cos(2 * y); }),
                              -1.0, -1.0, cell));
  for (const GroundParams& ground : grounds) {
    const auto t = MakeTerrain(ground);
    RandomStream r(7);
    double worst = 0;
    for (int i = 0; i < 400; ++i) {
      const double x = -0.9 + 2.8 * r.Uniform(), y = -0.9 + 0.9 * r.Uniform(), e = 1e-6;
      double hx, hy, a, b;
      t->Height(x, y, &hx, &hy);
      const double fx = (t->Height(x + e, y, &a, &b) - t->Height(x - e, y, &a, &b)) / (2 * e);
      const double fy = (t->Height(x, y + e, &a, &b) - t->Height(x, y - e, &a, &b)) / (2 * e);
      worst = std::max({worst, std::abs(hx - fx) / (1 + std::abs(fx)), std::abs(hy - fy) / (1 + std::abs(fy))});
    }
    std::printf("[measured] %s: worst gradient error %.2e\n", t->Describe().c_str(), worst);
    EXPECT_LT(worst, 1e-5) << t->Describe();
  }
}

TEST(Terrain, StepsRiseByTheirHeightAndStartAtX0) {
  GroundParams g;
  g.type = "stairs";
  g.height = 0.2;
  g.steps = 3;
  g.step_height = 0.05;
  g.step_length = 0.25;
  g.x0 = 1.0;
  const auto t = MakeTerrain(g);
  double a, b;
  EXPECT_EQ(t->Height(1.0 - g.edge / 2, 0.3, &a, &b), 0.2);   // flat before the first edge
  EXPECT_NEAR(t->Height(1.0, 0.3, &a, &b), 0.2 + 0.025, 1e-15);  // half way up the first edge
  EXPECT_NEAR(t->Height(1.12, -2.0, &a, &b), 0.25, 1e-15);        // first tread
  EXPECT_NEAR(t->Height(1.62, 5.0, &a, &b), 0.35, 1e-15);         // top, after three steps
  EXPECT_NEAR(t->Height(40.0, 0.0, &a, &b), 0.35, 1e-15);
}

// Spectrum of the roughness: N cosines of random direction and phase, |k| = k0 (0.5 + U), scaled
// by A sqrt(2/N): mean 0, RMS height A, and mean square slope A^2 E[|k|^2] = A^2 k0^2 13/12.
TEST(Terrain, RoughnessHasItsRmsHeightAndSlope) {
  GroundParams g;
  g.type = "rough";
  g.amplitude = 0.02;
  g.wavelength = 0.5;
  g.modes = 64;
  g.x0 = -100;  // fully faded in over the sampled area
  for (int seed : {1, 2}) {
    g.seed = seed;
    const auto t = MakeTerrain(g);
    double s = 0, s2 = 0, g2 = 0;
    int n = 0;
    for (int i = 0; i < 300; ++i)
      for (int j = 0; j < 300; ++j) {
        double hx, hy;
        const double h = t->Height(0.137 * i, 0.129 * j, &hx, &hy);
        s += h;
        s2 += h * h;
        g2 += hx * hx + hy * hy;
        ++n;
      }
    const double mean = s / n, rms = std::sqrt(s2 / n), slope = std::sqrt(g2 / n);
    const double k0 = 2 * kPi / g.wavelength, slope_expected = g.amplitude * k0 * std::sqrt(13.0 / 12.0);
    std::printf("[measured] rough seed %d: mean %.2e m, RMS %.5f m (A %.5f), RMS slope %.4f (spectrum %.4f)\n", seed,
                mean, rms, g.amplitude, slope, slope_expected);
    EXPECT_LT(std::abs(mean), 0.05 * g.amplitude);
    EXPECT_NEAR(rms, g.amplitude, 0.05 * g.amplitude);
    EXPECT_NEAR(slope, slope_expected, 0.15 * slope_expected);  // 64 random |k|: the sample's E[k^2]
  }
  // The start stays flat: nothing before x0.
  g.x0 = 2.0;
  const auto t = MakeTerrain(g);
  double a, b;
  EXPECT_EQ(t->Height(1.999, 0.7, &a, &b), 0.0);
  EXPECT_EQ(a, 0.0);
}

TEST(Terrain, ABicubicMapIsExactOnAPlaneAndAtItsSamples) {
  const double cell = 0.1, bx = 0.21, by = -0.13;
  const auto plane = [&](double x, double y) { return 0.3 + bx * x + by * y; };
  const auto t = MakeTerrain(MapGround(WriteMap("plane.csv", 30, 20, -1.5, -1.0, cell, plane), -1.5, -1.0, cell));
  RandomStream r(3);
  for (int i = 0; i < 200; ++i) {
    const double x = -1.3 + 2.5 * r.Uniform(), y = -0.8 + 1.5 * r.Uniform();  // inside, clear of the edges
    double hx, hy;
    EXPECT_NEAR(t->Height(x, y, &hx, &hy), plane(x, y), 1e-13);
    EXPECT_NEAR(hx, bx, 1e-12);
    EXPECT_NEAR(hy, by, 1e-12);
  }
  const auto bumpy = [](double x, double y) { return std::sin(7 * x + 3 * y * y); };
  const auto m = MakeTerrain(MapGround(WriteMap("bumpy.csv", 12, 9, 0.0, 0.0, cell, bumpy), 0.0, 0.0, cell));
  double a, b;
  for (int r2 = 0; r2 < 9; ++r2)
    for (int c = 0; c < 12; ++c)
      EXPECT_NEAR(m->Height(c * cell, r2 * cell, &a, &b), bumpy(c * cell, r2 * cell), 1e-15) << r2 << "," << c;
  // Outside the map: the edge samples.
  EXPECT_NEAR(m->Height(-5.0, 0.3, &a, &b), bumpy(0.0, 0.3), 1e-15);
}

TEST(Terrain, BadMapsGetOneLineNamingTheFileAndPlace) {
  const std::string ragged = TempPath("ragged.csv");
  std::ofstream(ragged) << "0,0,0\n0,0\n";
  test_util::ExpectErrorNaming([&] { MakeTerrain(MapGround(ragged, 0, 0, 0.1)); }, {ragged + ":2", "2 values", "3"}, true);
  const std::string word = TempPath("word.csv");
  std::ofstream(word) << "0,0,0\n0,high,0\n";
  test_util::ExpectErrorNaming([&] { MakeTerrain(MapGround(word, 0, 0, 0.1)); }, {word + ":2", "column 2"}, true);
  test_util::ExpectErrorNaming([&] { MakeTerrain(MapGround(TempPath("missing.csv"), 0, 0, 0.1)); }, {"missing.csv"}, true);
  GroundParams g;
  g.type = "map";
  test_util::ExpectErrorNaming([&] { MakeTerrain(g); }, {"ground.map"}, true);
  const std::string not_png = TempPath("fake.png");
  std::ofstream(not_png) << "0,0\n";
  test_util::ExpectErrorNaming([&] { MakeTerrain(MapGround(not_png, 0, 0, 0.1)); }, {"fake.png"}, true);
}

#ifdef GAITLAB_HAVE_PNG
// An 8- or 16-bit grey PNG of `value(c, r)`, written through libpng.
template <class F>
std::string WritePng(const std::string& name, int w, int h, int depth, F value) {
  const std::string path = TempPath(name);
  FILE* f = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, depth, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<png_byte> row(static_cast<size_t>(w) * depth / 8);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const unsigned v = value(c, r);
      if (depth == 16) {
        row[2 * c] = static_cast<png_byte>(v >> 8);
        row[2 * c + 1] = static_cast<png_byte>(v & 0xff);
      } else {
        row[c] = static_cast<png_byte>(v);
      }
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return path;
}

// PNG maps: pixel (column c, row r) at (map_x + c cell, map_y + r cell), height value / full
// scale * map_scale.
TEST(Terrain, APngMapReadsItsPixelsAsHeights) {
  ASSERT_TRUE(TerrainReadsPng());
  for (int depth : {8, 16}) {
    const unsigned full = depth == 16 ? 65535 : 255;
    const auto value = [&](int c, int r) { return (37u * c + 91u * r) % (full + 1); };
    GroundParams g = MapGround(WritePng("map" + std::to_string(depth) + ".png", 9, 7, depth, value), 0.5, -0.2, 0.04);
    g.map_scale = 0.3;
    const auto t = MakeTerrain(g);
    double a, b;
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 9; ++c)
        EXPECT_NEAR(t->Height(0.5 + c * 0.04, -0.2 + r * 0.04, &a, &b), 0.3 * value(c, r) / full, 1e-14)
            << depth << "-bit pixel " << c << "," << r;
  }
}
#endif

// A 10 kg sled, its rectangle level in the link frame, turned to lie on a height field tilted
// by theta along an azimuth that mixes x and y, released in static equilibrium: it stays, the
// normal forces carry m g cos(theta), friction m g sin(theta), and each sphere sits at the Hertz
// depth of its own load, measured from the geometry (its centre's distance to the plane).
TEST(TerrainContact, ASledOnATiltedHeightFieldSinksByHertzAlongTheNormal) {
  const double theta = 12 * kPi / 180, azimuth = 30 * kPi / 180, R = 0.02, m = 10.0;
  const double gx = std::tan(theta) * std::cos(azimuth), gy = std::tan(theta) * std::sin(azimuth);
  const auto z = [&](double x, double y) { return 0.1 + gx * x + gy * y; };
  const double cell = 0.05;
  PlantParams p = test_util::PlantParamsUnderTest();
  p.ground = MapGround(WriteMap("tilted.csv", 41, 41, -1.0, -1.0, cell, z), -1.0, -1.0, cell);
  Plant plant(test_util::Model(test_util::SledUrdf(m, 0.15, 0.10, R, 0.0), "sled"), p);
  const Vec3 n = Vec3(-gx, -gy, 1) / std::sqrt(1 + gx * gx + gy * gy);
  plant.SetBasePose(SimTK::Transform(SimTK::Rotation(SimTK::UnitVec3(n), SimTK::ZAxis), Vec3(0.0, 0.0, 0.5)));
  plant.PlaceOnGround(0.0);
  SettleAtStaticEquilibrium(plant);
  const Vec3 start = plant.CenterOfMass();
  const StepResult r = plant.Run(SimTK::Vector(0), 1.0);
  ASSERT_TRUE(r.ok()) << r.message;
  double fn_sum = 0, worst = 0;
  Vec3 f_sum(0);
  for (int i = 0; i < plant.NumFeet(); ++i) {
    const ContactSample c = plant.FootContact(i);
    const Vec3 centre = plant.FootPosition(i);
    const double d = R - (centre[2] - z(centre[0], centre[1])) * (~n * Vec3(0, 0, 1));  // plane distance
    const double d_hertz = test_util::HertzPenetration(c.normal_force, p.contact.stiffness, R);
    worst = std::max(worst, std::abs(d / d_hertz - 1));
    EXPECT_NEAR(~c.normal_G * n, 1.0, 1e-12);
    fn_sum += c.normal_force;
    f_sum += c.force_G;
  }
  const double w = m * kGravity, creep = (plant.CenterOfMass() - start).norm();
  std::printf("[measured] sled on a %.0f deg height field: sum Fn %.5f N (m g cos %.5f), |sum F| %.5f N (m g %.5f), "
              "worst depth vs Hertz %.3f%%, creep %.2e m in 1 s\n",
              theta * 180 / kPi, fn_sum, w * std::cos(theta), f_sum.norm(), w, 100 * worst, creep);
  EXPECT_NEAR(fn_sum, w * std::cos(theta), 0.005 * w);
  EXPECT_NEAR(f_sum[2], w, 0.005 * w);
  EXPECT_NEAR(std::hypot(f_sum[0], f_sum[1]), 0.0, 0.005 * w);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(creep, 1e-4);
}

// The sled sliding down a 50 deg incline, and HyQ standing on flat ground, three ways: the
// plane (ground.slope), a bicubic map of the same plane, and a rough ground of zero amplitude on
// the same slope (the height-field contact path with no feature): the same motion to round-off
// (measured 1.4e-15 m after the 1.2 m slide).
TEST(TerrainContact, HeightFieldsOfThePlaneMoveAsThePlaneDoes) {
  const double theta = 50 * kPi / 180, cell = 0.1;
  std::vector<PlantParams> grounds(3, test_util::PlantParamsUnderTest());
  grounds[0].ground.slope = theta;
  grounds[1].ground = MapGround(WriteMap("incline.csv", 61, 21, -3.0, -1.0, cell,
                                         [&](double x, double) { return x * std::tan(theta); }),
                                -3.0, -1.0, cell);
  grounds[2].ground.type = "rough";
  grounds[2].ground.amplitude = 0;
  grounds[2].ground.slope = theta;
  std::vector<Vec3> end;
  for (const PlantParams& p : grounds) {
    Plant plant(test_util::Model(test_util::SledUrdf(10.0, 0.15, 0.10, 0.02, theta), "sled"), p);
    // Dropped from 1 mm: placed at exactly zero clearance, a round-off of 1e-17 m decides whether
    // the first substep touches, and so where the friction anchors start (1e-13 m apart after one
    // tick, 5e-5 m after the slide): a discrete decision, not the surface.
    plant.PlaceOnGround(1e-3);
    const StepResult r = plant.Run(SimTK::Vector(0), 1.0);
    ASSERT_TRUE(r.ok()) << r.message;
    end.push_back(plant.CenterOfMass());
  }
  std::printf("[measured] sled after 1 s: plane (%.9f, %.9f), map differs by %.2e m, zero roughness by %.2e m\n",
              end[0][0], end[0][2], (end[1] - end[0]).norm(), (end[2] - end[0]).norm());
  EXPECT_LT(end[0][0], -0.5);  // it did slide
  EXPECT_LT((end[1] - end[0]).norm(), 1e-9);
  EXPECT_LT((end[2] - end[0]).norm(), 1e-9);

  PlantParams flat = test_util::PlantParamsUnderTest(), flat_map = flat;
  flat.ground.height = 0.05;
  flat_map.ground = MapGround(WriteMap("flat.csv", 40, 30, -2.0, -1.5, cell, [](double, double) { return 0.05; }),
                              -2.0, -1.5, cell);
  const RestResult a = RunRest(test_util::Hyq(), flat, 1.0), b = RunRest(test_util::Hyq(), flat_map, 1.0);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  ASSERT_EQ(a.feet.size(), b.feet.size());
  for (size_t i = 0; i < a.feet.size(); ++i) {
    EXPECT_NEAR(b.feet[i].penetration, a.feet[i].penetration, 1e-12) << a.feet[i].link;
    EXPECT_NEAR(b.feet[i].normal_force, a.feet[i].normal_force, 1e-8) << a.feet[i].link;
  }
}

TEST(TerrainContact, SimbodysContactModelsRefuseAHeightField) {
  PlantParams p;
  p.contact.model = "hunt_crossley";
  p.ground.type = "rough";
  test_util::ExpectErrorNaming([&] { Plant(test_util::Model(test_util::BallUrdf(1.0, 0.05), "ball"), p); },
                               {"contact.model = hunt_crossley", "ground.type = plane"}, true);
}

}  // namespace
}  // namespace gaitlab
