#include "plant/terrain.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "lib/error.h"
#include "lib/io.h"
#include "lib/random.h"

#ifdef GAITLAB_HAVE_PNG
#include <png.h>
#include <csetjmp>
#endif

namespace gaitlab {

using SimTK::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// C1 smoothstep: 0 below u = 0, 1 above u = 1, 3u^2 - 2u^3 between; *d gets its derivative.
double SmoothStep(double u, double* d) {
  if (u <= 0 || u >= 1) {
    *d = 0;
    return u <= 0 ? 0.0 : 1.0;
  }
  *d = 6 * u * (1 - u);
  return u * u * (3 - 2 * u);
}

// The plane, with the original contact arithmetic: n = (-sin, 0, cos), distance n . (p - p0).
class PlaneTerrain : public Terrain {
 public:
  explicit PlaneTerrain(const GroundParams& g)
      : g_(g), tan_slope_(std::tan(g.slope)), n_(Vec3(-std::sin(g.slope), 0, std::cos(g.slope))), p0_(0, 0, g.height) {}
  double Height(double x, double, double* dhdx, double* dhdy) const override {
    *dhdx = tan_slope_;
    *dhdy = 0;
    return g_.height + x * tan_slope_;
  }
  void Below(const Vec3& p, double* distance, SimTK::UnitVec3* normal) const override {
    *distance = ~n_ * (p - p0_);
    *normal = n_;
  }
  bool IsPlane() const override { return true; }
  std::string Describe() const override {
    return g_.slope == 0 ? "plane at z = " + Num(g_.height) + " m"
                         : "plane at z = " + Num(g_.height) + " m inclined " + Num(g_.slope * 180 / kPi) +
                               " deg (rising along +x)";
  }

 private:
  GroundParams g_;
  double tan_slope_;  // Height() runs every control tick (the measurement, the fall test)
  SimTK::UnitVec3 n_;
  Vec3 p0_;
};

// A height field: the feature of the kind, plus height and the inclination.
class HeightField : public Terrain {
 public:
  explicit HeightField(const GroundParams& g) : g_(g), tan_slope_(std::tan(g.slope)) {}
  double Height(double x, double y, double* dhdx, double* dhdy) const final {
    const double h = Feature(x, y, dhdx, dhdy);
    *dhdx += tan_slope_;
    return g_.height + x * tan_slope_ + h;
  }
  std::string Describe() const final {
    std::string s = DescribeFeature() + ", base z = " + Num(g_.height) + " m";
    if (g_.slope != 0) s += " inclined " + Num(g_.slope * 180 / kPi) + " deg";
    return s;
  }

 protected:
  virtual double Feature(double x, double y, double* dhdx, double* dhdy) const = 0;
  virtual std::string DescribeFeature() const = 0;
  GroundParams g_;

 private:
  double tan_slope_;
};

class StairsTerrain : public HeightField {
 public:
  StairsTerrain(const GroundParams& g, int steps) : HeightField(g), steps_(steps) {}

 protected:
  double Feature(double x, double, double* dhdx, double* dhdy) const override {
    double h = 0, dh = 0;
    *dhdy = 0;
    for (int i = 0; i < steps_; ++i) {
      const double u = (x - (g_.x0 + i * g_.step_length)) / g_.edge + 0.5;
      if (u <= 0) break;  // the later steps are further along +x
      double d;
      h += g_.step_height * SmoothStep(u, &d);
      dh += g_.step_height * d / g_.edge;
    }
    *dhdx = dh;
    return h;
  }
  std::string DescribeFeature() const override {
    if (steps_ == 1) return "step of " + Num(g_.step_height) + " m at x = " + Num(g_.x0) + " m (edge " + Num(g_.edge) + " m)";
    return "stairs: " + std::to_string(steps_) + " steps of " + Num(g_.step_height) + " m every " +
           Num(g_.step_length) + " m from x = " + Num(g_.x0) + " m (edge " + Num(g_.edge) + " m)";
  }

 private:
  int steps_;
};

class RoughTerrain : public HeightField {
 public:
  explicit RoughTerrain(const GroundParams& g) : HeightField(g) {
    RandomStream r(static_cast<std::uint64_t>(g.seed), 0x67726e64u /* "grnd" */);
    const double k0 = 2 * kPi / g.wavelength;
    for (int i = 0; i < g.modes; ++i) {
      const double k = k0 * (0.5 + r.Uniform()), dir = 2 * kPi * r.Uniform();
      modes_.push_back({k * std::cos(dir), k * std::sin(dir), 2 * kPi * r.Uniform()});
    }
    scale_ = g.amplitude * std::sqrt(2.0 / g.modes);  // each cosine has mean square 1/2
  }

 protected:
  double Feature(double x, double y, double* dhdx, double* dhdy) const override {
    double fade_d;
    const double fade = SmoothStep((x - g_.x0) / g_.wavelength, &fade_d);
    if (fade == 0 || g_.amplitude == 0) {
      *dhdx = *dhdy = 0;
      return 0;
    }
    double s = 0, sx = 0, sy = 0;
    for (const Mode& m : modes_) {
      const double a = m.kx * x + m.ky * y + m.phase;
      const double c = std::cos(a), sn = std::sin(a);
      s += c;
      sx -= m.kx * sn;
      sy -= m.ky * sn;
    }
    *dhdx = scale_ * (fade * sx + fade_d / g_.wavelength * s);
    *dhdy = scale_ * fade * sy;
    return scale_ * fade * s;
  }
  std::string DescribeFeature() const override {
    return "rough: RMS " + Num(g_.amplitude) + " m, wavelength " + Num(g_.wavelength) + " m, " +
           std::to_string(g_.modes) + " modes, seed " + std::to_string(g_.seed) + ", from x = " + Num(g_.x0) + " m";
  }

 private:
  struct Mode {
    double kx, ky, phase;
  };
  std::vector<Mode> modes_;
  double scale_ = 0;
};

// Catmull-Rom weights of the four samples around t in [0, 1) and their derivatives in t.
void CatmullRom(double t, double w[4], double dw[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t + 2 * t2 - t3);
  w[1] = 0.5 * (2 - 5 * t2 + 3 * t3);
  w[2] = 0.5 * (t + 4 * t2 - 3 * t3);
  w[3] = 0.5 * (-t2 + t3);
  dw[0] = 0.5 * (-1 + 4 * t - 3 * t2);
  dw[1] = 0.5 * (-10 * t + 9 * t2);
  dw[2] = 0.5 * (1 + 8 * t - 9 * t2);
  dw[3] = 0.5 * (-2 * t + 3 * t2);
}

class MapTerrain : public HeightField {
 public:
  MapTerrain(const GroundParams& g, std::vector<double> z, int nx, int ny)
      : HeightField(g), z_(std::move(z)), nx_(nx), ny_(ny) {}

 protected:
  double Feature(double x, double y, double* dhdx, double* dhdy) const override {
    const double gx = (x - g_.map_x) / g_.cell, gy = (y - g_.map_y) / g_.cell;
    const double fx = std::floor(gx), fy = std::floor(gy);
    double wx[4], dwx[4], wy[4], dwy[4];
    CatmullRom(gx - fx, wx, dwx);
    CatmullRom(gy - fy, wy, dwy);
    const long ix = static_cast<long>(std::clamp(fx, -2.0, double(nx_))), iy = static_cast<long>(std::clamp(fy, -2.0, double(ny_)));
    double h = 0, hx = 0, hy = 0;
    for (int j = 0; j < 4; ++j) {
      const long r = std::clamp<long>(iy - 1 + j, 0, ny_ - 1);
      for (int i = 0; i < 4; ++i) {
        const long c = std::clamp<long>(ix - 1 + i, 0, nx_ - 1);
        const double v = z_[static_cast<size_t>(r * nx_ + c)];
        h += wy[j] * wx[i] * v;
        hx += wy[j] * dwx[i] * v;
        hy += dwy[j] * wx[i] * v;
      }
    }
    *dhdx = hx / g_.cell;
    *dhdy = hy / g_.cell;
    return h;
  }
  std::string DescribeFeature() const override {
    return "height map " + g_.map + " (" + std::to_string(nx_) + " x " + std::to_string(ny_) + " samples, cell " +
           Num(g_.cell) + " m, from (" + Num(g_.map_x) + ", " + Num(g_.map_y) + ") m)";
  }

 private:
  std::vector<double> z_;
  int nx_, ny_;
};

bool EndsWith(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  std::string end = s.substr(s.size() - tail.size());
  std::transform(end.begin(), end.end(), end.begin(), [](unsigned char c) { return std::tolower(c); });
  return end == tail;
}

// CSV: one row of heights per line (commas or white space between numbers), '#' comments.
void ReadCsvMap(const std::string& path, std::vector<double>* z, int* nx, int* ny) {
  const std::string text = ReadFile(path, "ground.map");
  *nx = -1;
  *ny = 0;
  size_t pos = 0;
  int line_no = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    if (line.find_first_not_of(' ') == std::string::npos) {
      if (pos > text.size()) break;
      continue;
    }
    int count = 0;
    const char* s = line.c_str();
    while (true) {
      while (*s == ' ') ++s;
      if (!*s) break;
      char* e = nullptr;
      errno = 0;
      const double v = std::strtod(s, &e);
      Require(e != s && errno == 0 && std::isfinite(v) && (*e == ' ' || *e == '\0'),
              "ground.map: " + path + ":" + std::to_string(line_no) + ": column " + std::to_string(count + 1) +
                  " is not a finite number");
      z->push_back(v);
      ++count;
      s = e;
    }
    if (*nx < 0) *nx = count;
    Require(count == *nx, "ground.map: " + path + ":" + std::to_string(line_no) + ": " + std::to_string(count) +
                              " values where the first row has " + std::to_string(*nx));
    ++*ny;
    if (pos > text.size()) break;
  }
  Require(*ny >= 1 && *nx >= 1, "ground.map: " + path + ": no heights");
}

#ifdef GAITLAB_HAVE_PNG
void ReadPngMap(const std::string& path, double scale, std::vector<double>* z, int* nx, int* ny) {
  FILE* f = std::fopen(path.c_str(), "rb");
  Require(f != nullptr, "ground.map: cannot open " + path + " (" + std::strerror(errno) + ")");
  png_byte sig[8];
  const bool is_png = std::fread(sig, 1, 8, f) == 8 && png_sig_cmp(sig, 0, 8) == 0;
  if (!is_png) {
    std::fclose(f);
    throw Error("ground.map: " + path + " is not a PNG file");
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  std::string why;
  std::vector<png_byte> data;
  png_uint_32 w = 0, h = 0;
  int depth = 0;
  if (png && info && setjmp(png_jmpbuf(png)) == 0) {
    png_init_io(png, f);
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    w = png_get_image_width(png, info);
    h = png_get_image_height(png, info);
    depth = png_get_bit_depth(png, info);
    const int type = png_get_color_type(png, info);
    if ((type != PNG_COLOR_TYPE_GRAY && type != PNG_COLOR_TYPE_GRAY_ALPHA) || (depth != 8 && depth != 16)) {
      why = "a PNG height map must be 8- or 16-bit greyscale";
    } else if (w < 1 || h < 1 || static_cast<double>(w) * h > 4.0e7) {
      why = "a PNG height map must hold 1 to 4e7 pixels";
    } else {
      if (type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_strip_alpha(png);
      png_read_update_info(png, info);
      const size_t row = png_get_rowbytes(png, info);
      data.resize(row * h);
      std::vector<png_bytep> rows(h);
      for (png_uint_32 r = 0; r < h; ++r) rows[r] = data.data() + r * row;
      png_read_image(png, rows.data());
    }
  } else {
    why = "damaged PNG";
  }
  png_destroy_read_struct(png ? &png : nullptr, info ? &info : nullptr, nullptr);
  std::fclose(f);
  Require(why.empty(), "ground.map: " + path + ": " + why);
  *nx = static_cast<int>(w);
  *ny = static_cast<int>(h);
  const double full = depth == 16 ? 65535.0 : 255.0;
  z->resize(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < z->size(); ++i) {
    const double v = depth == 16 ? 256.0 * data[2 * i] + data[2 * i + 1] : data[i];
    (*z)[i] = scale * v / full;
  }
}
#endif

}  // namespace

void Terrain::Below(const Vec3& p, double* distance, SimTK::UnitVec3* normal) const {
  double hx, hy;
  double h = Height(p[0], p[1], &hx, &hy);
  Vec3 n(-hx, -hy, 1);
  double norm = n.norm();
  const double d = (p[2] - h) / norm;  // above the tangent plane at (p_x, p_y, h)
  const Vec3 f = p - (d / norm) * n;   // p projected onto that plane
  h = Height(f[0], f[1], &hx, &hy);
  n = Vec3(-hx, -hy, 1);
  norm = n.norm();
  *distance = (~n * (p - Vec3(f[0], f[1], h))) / norm;
  *normal = SimTK::UnitVec3(n / norm, true);
}

bool TerrainReadsPng() {
#ifdef GAITLAB_HAVE_PNG
  return true;
#else
  return false;
#endif
}

std::shared_ptr<const Terrain> MakeTerrain(const GroundParams& g) {
  RequireValid(g);
  if (g.type == "plane") return std::make_shared<PlaneTerrain>(g);
  if (g.type == "step") return std::make_shared<StairsTerrain>(g, 1);
  if (g.type == "stairs") return std::make_shared<StairsTerrain>(g, g.steps);
  if (g.type == "rough") return std::make_shared<RoughTerrain>(g);
  std::vector<double> z;
  int nx = 0, ny = 0;
  if (EndsWith(g.map, ".png")) {
#ifdef GAITLAB_HAVE_PNG
    ReadPngMap(g.map, g.map_scale, &z, &nx, &ny);
#else
    throw Error("ground.map: " + g.map + ": this build reads no PNG (libpng was not found; scripts/setup.sh installs it), use a .csv map");
#endif
  } else {
    ReadCsvMap(g.map, &z, &nx, &ny);
  }
  return std::make_shared<MapTerrain>(g, std::move(z), nx, ny);
}

}  // namespace gaitlab
