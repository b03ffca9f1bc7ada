#include "learn/runtime/gait_runtime.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace gaitlab::runtime {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr size_t kMaxInputs = 100000;  // refused before anything is allocated for them

[[noreturn]] void Fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

const nlohmann::json& Field(const nlohmann::json& j, const char* key, const std::string& where,
                            const std::string& source) {
  if (!j.is_object() || !j.contains(key)) Fail(source, where + " has no \"" + key + "\"");
  return j.at(key);
}

double Number(const nlohmann::json& j, const char* key, const std::string& where, const std::string& source) {
  const nlohmann::json& v = Field(j, key, where, source);
  if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(source, where + "." + key + " is not a finite number");
  return v.get<double>();
}

// The finite numbers of list `v` (named `what` in errors); `expect` > 0: exactly that many.
std::vector<double> NumberList(const nlohmann::json& v, const std::string& what, const std::string& source,
                               size_t expect = 0) {
  if (!v.is_array() || v.size() > kMaxInputs * kMaxInputs) Fail(source, what + " is not a list");
  if (expect && v.size() != expect)
    Fail(source, what + " has " + std::to_string(v.size()) + " values, expected " + std::to_string(expect));
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) Fail(source, what + " holds a non-finite value");
    out.push_back(x.get<double>());
  }
  return out;
}

std::vector<double> Numbers(const nlohmann::json& j, const char* key, const std::string& where,
                            const std::string& source, size_t expect = 0) {
  return NumberList(Field(j, key, where, source), where + "." + key, source, expect);
}

int Index(const std::vector<std::string>& names, const std::string& name, const std::string& source) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) Fail(source, "no parameter \"" + name + "\"");
  return static_cast<int>(it - names.begin());
}

}  // namespace

GaitRuntime GaitRuntime::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the gait runtime file");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("not JSON: ") + e.what());
  }
  return FromJson(j, path);
}

GaitRuntime GaitRuntime::FromJson(const nlohmann::json& j, const std::string& source) {
  if (j.is_object() && j.contains("format") && j.at("format") == "gaitlab-speed-model") return FromSpeedModelJson(j, source);
  if (!j.is_object() || !j.contains("format") || j.at("format") != "gaitlab-gait-runtime")
    Fail(source, "not a gaitlab gait runtime file (format \"gaitlab-gait-runtime\", or a \"gaitlab-speed-model\" model.json)");
  if (Number(j, "version", "runtime", source) != 1) Fail(source, "runtime version is not 1");
  GaitRuntime r;
  const std::vector<double> inputs = Numbers(j, "inputs", "runtime", source);
  if (inputs.empty() || inputs.size() > kMaxInputs) Fail(source, "runtime.inputs: need 1.." + std::to_string(kMaxInputs) + " speeds");
  const size_t n = inputs.size();
  r.inputs_ = Eigen::Map<const Eigen::VectorXd>(inputs.data(), static_cast<Eigen::Index>(n));
  r.learned_min_ = Number(j, "learned_min", "runtime", source);
  r.learned_max_ = Number(j, "learned_max", "runtime", source);
  r.ReadClampsAndBasis(Field(j, "clamps", "runtime", source), "runtime.clamps", j, "runtime", source);
  r.fixed_wcpg_ = j.contains("fixed_wcpg") ? j.at("fixed_wcpg") : nlohmann::json::object();

  const nlohmann::json& mats = Field(j, "matrices", "runtime", source);
  if (!mats.is_array()) Fail(source, "runtime.matrices is not a list");
  std::vector<std::vector<double>> raw;
  for (size_t m = 0; m < mats.size(); ++m)
    raw.push_back(NumberList(mats[m], "runtime.matrices[" + std::to_string(m) + "]", source));
  auto matrix = [&](const nlohmann::json& o, const char* key, Eigen::Index rows, Eigen::Index cols,
                    const std::string& where) {
    const double i = Number(o, key, where, source);
    if (i < 0 || i >= static_cast<double>(raw.size()) || i != std::floor(i)) Fail(source, where + "." + key + " out of range");
    const std::vector<double>& v = raw[static_cast<size_t>(i)];
    if (v.size() != static_cast<size_t>(rows * cols))
      Fail(source, where + "." + key + ": matrix of " + std::to_string(v.size()) + " values, expected " +
                       std::to_string(rows * cols));
    // One matrix per index; the same index may serve many outputs (one factor per hyperparameter set).
    const int idx = static_cast<int>(i);
    if (r.matrices_.size() < raw.size()) r.matrices_.resize(raw.size());
    if (r.matrices_[static_cast<size_t>(idx)].size() == 0)
      r.matrices_[static_cast<size_t>(idx)] = Eigen::Map<const Eigen::MatrixXd>(v.data(), rows, cols);
    else if (r.matrices_[static_cast<size_t>(idx)].rows() != rows)
      Fail(source, where + "." + key + ": matrix used with two shapes");
    return idx;
  };

  const nlohmann::json& outs = Field(j, "outputs", "runtime", source);
  if (!outs.is_array() || outs.empty()) Fail(source, "runtime.outputs is not a non-empty list");
  for (size_t k = 0; k < outs.size(); ++k) {
    const std::string where = "runtime.outputs[" + std::to_string(k) + "]";
    const nlohmann::json& o = outs[k];
    const nlohmann::json& name = Field(o, "name", where, source);
    const nlohmann::json& kind = Field(o, "kind", where, source);
    if (!name.is_string() || !kind.is_string()) Fail(source, where + ": name and kind must be strings");
    Output out;
    out.mean = Number(o, "mean", where, source);
    out.scale = Number(o, "scale", where, source);
    const std::string kd = kind.get<std::string>();
    if (kd == "constant") {
      out.kind = Kind::kConstant;
    } else if (kd == "gp") {
      out.kind = Kind::kGp;
      out.length_scale = Number(o, "length_scale", where, source);
      out.signal_variance = Number(o, "signal_variance", where, source);
      out.noise = Number(o, "noise", where, source);
      if (!(out.length_scale > 0)) Fail(source, where + ".length_scale must be > 0");
      out.chol = matrix(o, "chol_index", static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n), where);
    } else if (kd == "poly") {
      out.kind = Kind::kPoly;
      const double deg = Number(o, "degree", where, source);
      if (deg != 0 && deg != 1) Fail(source, where + ".degree must be 0 or 1");
      out.degree = static_cast<int>(deg);
      out.centre = Number(o, "centre", where, source);
      out.half_span = Number(o, "half_span", where, source);
      out.noise = Number(o, "noise", where, source);
      out.design = matrix(o, "design_index", static_cast<Eigen::Index>(n), out.degree + 1, where);
      out.k_inv = matrix(o, "k_inv_index", static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n), where);
    } else {
      Fail(source, where + ".kind \"" + kd + "\" is not constant, gp or poly");
    }
    if (out.kind != Kind::kConstant) {
      const std::vector<double> a = Numbers(o, "alpha", where, source, n);
      out.alpha = Eigen::Map<const Eigen::VectorXd>(a.data(), static_cast<Eigen::Index>(n));
    }
    r.names_.push_back(name.get<std::string>());
    r.outputs_.push_back(std::move(out));
  }
  r.Finish(source);
  return r;
}

void GaitRuntime::ReadClampsAndBasis(const nlohmann::json& clamps, const std::string& clamps_where,
                                     const nlohmann::json& basis, const std::string& basis_where,
                                     const std::string& source) {
  min_step_height_ = Number(clamps, "min_step_height", clamps_where, source);
  min_duty_ = Number(clamps, "min_duty", clamps_where, source);
  max_duty_ = Number(clamps, "max_duty", clamps_where, source);
  min_frequency_ = Number(clamps, "min_frequency", clamps_where, source);
  const double nb = Number(basis, "n_bases", basis_where, source);
  const double iota = Number(basis, "intersection", basis_where, source);
  if (nb < 2 || nb > 256 || nb != std::floor(nb)) Fail(source, basis_where + ".n_bases must be an integer in [2, 256]");
  if (!(iota > 0 && iota < 1)) Fail(source, basis_where + ".intersection must lie in (0, 1)");
  n_bases_ = static_cast<int>(nb);
  width_ = std::log(iota) / (std::cos(kPi / n_bases_) - 1);  // as gait/von_mises.h's VonMisesWidth
}

void GaitRuntime::Finish(const std::string& source) {
  const size_t n = static_cast<size_t>(inputs_.size());
  // Kernels and distinct inputs (see Kernel).
  for (size_t i = 0; i < n; ++i) {
    int found = -1;
    for (Eigen::Index u = 0; u < distinct_inputs_.size(); ++u)
      if (distinct_inputs_[u] == inputs_[static_cast<Eigen::Index>(i)]) found = static_cast<int>(u);
    if (found < 0) {
      distinct_inputs_.conservativeResize(distinct_inputs_.size() + 1);
      distinct_inputs_[distinct_inputs_.size() - 1] = inputs_[static_cast<Eigen::Index>(i)];
      found = static_cast<int>(distinct_inputs_.size() - 1);
    }
    distinct_of_.push_back(found);
  }
  kernel_of_.assign(outputs_.size(), -1);
  for (size_t d = 0; d < outputs_.size(); ++d) {
    const Output& o = outputs_[d];
    if (o.kind != Kind::kGp) continue;
    size_t k = 0;
    while (k < kernels_.size() &&
           !(kernels_[k].length_scale == o.length_scale && kernels_[k].signal_variance == o.signal_variance &&
             kernels_[k].noise == o.noise && kernels_[k].chol == o.chol))
      ++k;
    if (k == kernels_.size()) {
      Kernel K;
      K.length_scale = o.length_scale;
      K.signal_variance = o.signal_variance;
      K.noise = o.noise;
      K.chol = o.chol;
      const Eigen::MatrixXd& L = matrices_[static_cast<size_t>(o.chol)];
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(L.rows(), distinct_inputs_.size());
      for (size_t i = 0; i < n; ++i) P(static_cast<Eigen::Index>(i), distinct_of_[i]) = 1.0;
      K.solve_distinct = L.triangularView<Eigen::Lower>().solve(P);
      kernels_.push_back(std::move(K));
    }
    kernels_[k].outputs.push_back(static_cast<int>(d));
    kernel_of_[d] = static_cast<int>(k);
  }
  for (Kernel& k : kernels_) {
    const Eigen::Index m = static_cast<Eigen::Index>(k.outputs.size());
    k.alpha = Eigen::MatrixXd::Zero(distinct_inputs_.size(), m);
    k.mean.resize(m);
    k.scale.resize(m);
    for (Eigen::Index c = 0; c < m; ++c) {
      const Output& o = outputs_[static_cast<size_t>(k.outputs[static_cast<size_t>(c)])];
      for (size_t i = 0; i < n; ++i) k.alpha(distinct_of_[i], c) += o.alpha[static_cast<Eigen::Index>(i)];
      k.mean[c] = o.mean;
      k.scale[c] = o.scale;
    }
  }
  const char* wcpg[] = {"H", "L", "d", "f", "V"};
  for (int i = 0; i < 5; ++i)
    if (Index(names_, wcpg[i], source) != i) Fail(source, std::string("parameter ") + wcpg[i] + " out of place");
  const char* groups[] = {"kp_haa", "kp_hfe", "kp_kfe", "kd_haa", "kd_hfe", "kd_kfe"};
  for (int g = 0; g < 6; ++g) {
    gain_begin_[g] = Index(names_, std::string(groups[g]) + "[0]", source);
    for (int i = 1; i < n_bases_; ++i)
      if (Index(names_, std::string(groups[g]) + "[" + std::to_string(i) + "]", source) != gain_begin_[g] + i)
        Fail(source, std::string(groups[g]) + " weights are not consecutive");
  }
  const char* trunk[] = {"kp_roll", "kd_roll", "kp_pitch", "kd_pitch"};
  for (int t = 0; t < 4; ++t) trunk_[t] = Index(names_, trunk[t], source);
}

GaitRuntime GaitRuntime::FromSpeedModelJson(const nlohmann::json& j, const std::string& source) {
  GaitRuntime r;
  const nlohmann::json& names = Field(j, "parameters", "model", source);
  if (!names.is_array()) Fail(source, "model.parameters is not a list");
  std::vector<std::string> all;
  for (const auto& n : names) {
    if (!n.is_string()) Fail(source, "model.parameters holds a non-string");
    all.push_back(n.get<std::string>());
  }
  const nlohmann::json& learned = Field(j, "learned", "model", source);
  if (!learned.is_array() || learned.empty()) Fail(source, "model.learned is not a non-empty list");
  r.learned_min_ = r.learned_max_ = Number(learned[0], "speed", "model.learned[0]", source);
  for (size_t i = 0; i < learned.size(); ++i) {
    const double v = Number(learned[i], "speed", "model.learned[" + std::to_string(i) + "]", source);
    r.learned_min_ = std::min(r.learned_min_, v);
    r.learned_max_ = std::max(r.learned_max_, v);
  }
  const nlohmann::json& fixed = Field(j, "fixed", "model", source);
  r.ReadClampsAndBasis(Field(j, "options", "model", source), "model.options", fixed, "model.fixed", source);
  r.fixed_wcpg_ = fixed.contains("wcpg") ? fixed.at("wcpg") : nlohmann::json::object();

  for (const char* group : {"wcpg", "kp", "kd", "trunk"}) {
    const std::string where = std::string("model.groups.") + group;
    const nlohmann::json& g = Field(Field(j, "groups", "model", source), group, "model.groups", source);
    const nlohmann::json& m = Field(Field(j, "models", "model", source), group, "model.models", source);
    const std::vector<double> x = Numbers(g, "inputs", where, source);
    if (x.empty() || x.size() > kMaxInputs) Fail(source, where + ".inputs: need 1.." + std::to_string(kMaxInputs) + " speeds");
    const Eigen::Index n = static_cast<Eigen::Index>(x.size());
    if (r.inputs_.size() == 0) r.inputs_ = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
    if (r.inputs_.size() != n || r.inputs_ != Eigen::Map<const Eigen::VectorXd>(x.data(), n))
      Fail(source, where + ".inputs differ from the first group's");
    const double floor = Number(Field(g, "options", where, source), "noise_variance_floor", where + ".options", source);
    const nlohmann::json& outs = Field(g, "outputs", where, source);
    const nlohmann::json& kinds = Field(m, "models", "model.models." + std::string(group), source);
    if (!outs.is_array() || !kinds.is_array() || kinds.size() != outs.size())
      Fail(source, where + ": outputs and models." + group + ".models differ in number");
    const std::vector<double> c_noise = Numbers(m, "constant_noise_variance", "model.models." + std::string(group), source, outs.size());
    const std::vector<double> l_noise = Numbers(m, "linear_noise_variance", "model.models." + std::string(group), source, outs.size());
    const double lo = r.inputs_.minCoeff(), hi = r.inputs_.maxCoeff();
    const double centre = 0.5 * (lo + hi), half_span = std::max(0.5 * (hi - lo), 1e-12);
    std::vector<std::pair<std::array<double, 3>, int>> factors;  // GP hyperparameters -> matrix
    int design[2] = {-1, -1};
    for (size_t d = 0; d < outs.size(); ++d) {
      const std::string w = where + ".outputs[" + std::to_string(d) + "]";
      const nlohmann::json& o = outs[d];
      Output out;
      out.mean = Number(o, "mean", w, source);
      out.scale = Number(o, "scale", w, source);
      const nlohmann::json& constant = Field(o, "constant", w, source);
      if (!constant.is_boolean()) Fail(source, w + ".constant is not true/false");
      const std::vector<double> t = Numbers(o, "targets", w, source, x.size());
      const std::string kind = kinds[d].is_string() ? kinds[d].get<std::string>() : "";
      if (kind != "gp" && kind != "constant" && kind != "linear") Fail(source, "model.models." + std::string(group) + " names an unknown model");
      if (!constant.get<bool>()) {
        if (!(out.scale > 0)) Fail(source, w + ".scale must be > 0");
        Eigen::VectorXd y(n);
        for (Eigen::Index i = 0; i < n; ++i) y[i] = (t[static_cast<size_t>(i)] - out.mean) / out.scale;
        if (kind == "gp") {
          // As GaussianProcess::Factorise: K = sf2 exp(-d^2 / 2l^2) + (sn2 + floor) I = L L'.
          const nlohmann::json& h = Field(o, "hyperparameters", w, source);
          out.kind = Kind::kGp;
          out.length_scale = Number(h, "length_scale", w + ".hyperparameters", source);
          out.signal_variance = Number(h, "signal_variance", w + ".hyperparameters", source);
          const double sn2 = Number(h, "noise_variance", w + ".hyperparameters", source);
          if (!(out.length_scale > 0)) Fail(source, w + ".hyperparameters.length_scale must be > 0");
          out.noise = sn2 + floor;
          Eigen::MatrixXd K(n, n);
          const double inv_two_l2 = 0.5 / (out.length_scale * out.length_scale);
          for (Eigen::Index c = 0; c < n; ++c)
            for (Eigen::Index i = 0; i < n; ++i) {
              const double dx = r.inputs_[i] - r.inputs_[c];
              K(i, c) = out.signal_variance * std::exp(-dx * dx * inv_two_l2);
            }
          K.diagonal().array() += out.noise;
          const Eigen::LLT<Eigen::MatrixXd> llt(K);
          if (llt.info() != Eigen::Success) Fail(source, w + ": kernel matrix not positive definite");
          const std::array<double, 3> key{out.length_scale, out.signal_variance, sn2};
          auto it = std::find_if(factors.begin(), factors.end(), [&](const auto& f) { return f.first == key; });
          if (it == factors.end()) {
            r.matrices_.push_back(llt.matrixL());
            factors.emplace_back(key, static_cast<int>(r.matrices_.size() - 1));
            it = factors.end() - 1;
          }
          out.chol = it->second;
          out.alpha = llt.solve(y);
        } else {
          // As PolynomialSpeedModel::Factorise: K = Phi Phi' + (noise + floor) I.
          out.kind = Kind::kPoly;
          out.degree = kind == "linear" ? 1 : 0;
          out.centre = centre;
          out.half_span = half_span;
          out.noise = (kind == "linear" ? l_noise[d] : c_noise[d]) + floor;
          Eigen::MatrixXd Phi(n, out.degree + 1);
          for (Eigen::Index i = 0; i < n; ++i) {
            Phi(i, 0) = 1.0;
            if (out.degree == 1) Phi(i, 1) = (r.inputs_[i] - centre) / half_span;
          }
          Eigen::MatrixXd K = Phi * Phi.transpose();
          K.diagonal().array() += out.noise;
          const Eigen::LLT<Eigen::MatrixXd> llt(K);
          if (llt.info() != Eigen::Success) Fail(source, w + ": kernel matrix not positive definite");
          if (design[out.degree] < 0) {
            r.matrices_.push_back(Phi);
            design[out.degree] = static_cast<int>(r.matrices_.size() - 1);
          }
          out.design = design[out.degree];
          r.matrices_.push_back(llt.solve(Eigen::MatrixXd::Identity(n, n)));
          out.k_inv = static_cast<int>(r.matrices_.size() - 1);
          out.alpha = llt.solve(y);
        }
      }
      r.outputs_.push_back(std::move(out));
    }
  }
  if (r.outputs_.size() != all.size()) Fail(source, "model.parameters lists " + std::to_string(all.size()) +
                                                        " names for " + std::to_string(r.outputs_.size()) + " outputs");
  r.names_ = all;
  r.Finish(source);
  return r;
}

GaitQuery GaitRuntime::NewQuery() const {
  GaitQuery q;
  const size_t p = outputs_.size();
  q.mean.assign(p, 0);
  q.raw_mean.assign(p, 0);
  q.sd.assign(p, 0);
  q.sd_mean.assign(p, 0);
  q.clamped.assign(p, 0);
  q.work.resize(inputs_.size());
  q.work2.resize(inputs_.size());
  q.distinct.resize(distinct_inputs_.size());
  Eigen::Index most = 1;
  for (const Kernel& k : kernels_) most = std::max<Eigen::Index>(most, static_cast<Eigen::Index>(k.outputs.size()));
  q.block.resize(most);
  return q;
}

void GaitRuntime::Predict(double speed, GaitQuery* q, bool with_sd) const {
  if (!std::isfinite(speed)) throw std::invalid_argument("gait runtime: speed is not finite");
  q->speed = speed;
  q->extrapolated = speed < learned_min_ || speed > learned_max_;
  // Gaussian processes, kernel by kernel (as GaussianProcess::Predict): k_i = sf2 exp(-(v -
  // x_i)^2 / 2l^2), mean = m + s k'alpha, and for the sds var = s^2 max(0, sf2 - |L^-1 k|^2),
  // plus the noise for a newly learned policy; k is evaluated at the distinct learned speeds only
  // (replicates repeat a speed), alpha and L^-1 folded onto them at load.
  for (size_t c = 0; c < kernels_.size(); ++c) {
    const Kernel& K = kernels_[c];
    const double inv_two_l2 = 0.5 / (K.length_scale * K.length_scale);
    for (Eigen::Index u = 0; u < distinct_inputs_.size(); ++u) {
      const double dx = speed - distinct_inputs_[u];
      q->distinct[u] = K.signal_variance * std::exp(-dx * dx * inv_two_l2);
    }
    const Eigen::Index m = static_cast<Eigen::Index>(K.outputs.size());
    auto block = q->block.head(m);
    block.noalias() = K.alpha.transpose() * q->distinct;
    for (Eigen::Index o = 0; o < m; ++o)
      q->raw_mean[static_cast<size_t>(K.outputs[static_cast<size_t>(o)])] = K.mean[o] + K.scale[o] * block[o];
    if (!with_sd) continue;
    Eigen::VectorXd& v = q->work2;
    v.noalias() = K.solve_distinct * q->distinct;
    const double var = std::max(0.0, K.signal_variance - v.squaredNorm());
    const double sd_mean = std::sqrt(var), sd_new = std::sqrt(var + K.noise);  // per unit scale
    for (Eigen::Index o = 0; o < m; ++o) {
      const size_t d = static_cast<size_t>(K.outputs[static_cast<size_t>(o)]);
      const double s = std::abs(K.scale[o]);
      q->sd_mean[d] = s * sd_mean;
      q->sd[d] = s * sd_new;
    }
  }
  Eigen::VectorXd& k = q->work;
  Eigen::VectorXd& v = q->work2;
  for (size_t d = 0; d < outputs_.size(); ++d) {
    const Output& o = outputs_[d];
    if (o.kind == Kind::kConstant) {
      q->raw_mean[d] = o.mean;
      q->sd_mean[d] = q->sd[d] = 0;
    } else if (o.kind == Kind::kPoly) {
      // As PolynomialSpeedModel::Predict: phi = (1, (v - c) / h), k = design phi,
      // var = s^2 max(0, |phi|^2 - k' K^-1 k) (+ noise).
      const double phi1 = o.degree == 1 ? (speed - o.centre) / o.half_span : 0.0;
      const Eigen::MatrixXd& X = matrices_[static_cast<size_t>(o.design)];
      if (o.degree == 1)
        k.noalias() = X.col(0) + phi1 * X.col(1);
      else
        k = X.col(0);
      q->raw_mean[d] = o.mean + o.scale * k.dot(o.alpha);
      if (!with_sd) continue;
      v.noalias() = matrices_[static_cast<size_t>(o.k_inv)] * k;
      const double var = std::max(0.0, 1.0 + phi1 * phi1 - k.dot(v));
      q->sd_mean[d] = std::sqrt(o.scale * o.scale * var);
      q->sd[d] = std::sqrt(o.scale * o.scale * (var + o.noise));
    }
  }
  // Clamps of SpeedModel::PredictDetail.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto clamp = [q](size_t d, double lo, double hi) {
    const double c = std::min(std::max(q->raw_mean[d], lo), hi);
    q->clamped[d] = c != q->raw_mean[d];
    q->mean[d] = c;
  };
  for (size_t d = 0; d < outputs_.size(); ++d) {
    if (d == kH)
      clamp(d, min_step_height_, kInf);
    else if (d == kD)
      clamp(d, min_duty_, max_duty_);
    else if (d == kF)
      clamp(d, min_frequency_, kInf);
    else if (d >= 5)
      clamp(d, 0.0, kInf);
    else
      clamp(d, -kInf, kInf);
  }
}

double GaitRuntime::Gain(const GaitQuery& q, GainKind kind, JointGroupIndex group, double phase, double* sd) const {
  const int begin = gain_begin_[static_cast<size_t>(3 * kind + group)];
  double num = 0, den = 0, var = 0, den2 = 0;
  for (int i = 0; i < n_bases_; ++i) {
    const double psi = std::exp(width_ * (std::cos(phase - kTwoPi * i / n_bases_) - 1));
    num += q.mean[static_cast<size_t>(begin + i)] * psi;
    den += psi;
    const double s = q.sd[static_cast<size_t>(begin + i)];
    var += psi * psi * s * s;
  }
  den2 = den * den;
  if (sd) *sd = std::sqrt(var / den2);
  return num / den;
}

double GaitRuntime::Trunk(const GaitQuery& q, TrunkGain which, double* sd) const {
  const size_t d = static_cast<size_t>(trunk_[static_cast<size_t>(which)]);
  if (sd) *sd = q.sd[d];
  return q.mean[d];
}

}  // namespace gaitlab::runtime
