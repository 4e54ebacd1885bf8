#include "tdes/es/perturbation.h"

#include <algorithm>
#include <stdexcept>

#include "tdes/core/error.h"

namespace tdes {
namespace {

// Every law once: its name, the es.method that selects it (the config, tdes-refine --method, the
// sweep's method column) and whether its support is [-1, 1]. A new law is a row here, a LawKind
// and its cases in Sample, Density, Cdf and the constructor (docs/architecture.md).
struct LawEntry {
  const char* name;
  const char* method;
  LawKind kind;
  bool bounded;
};

constexpr LawEntry kLaws[] = {
    {"triangular", "tdes", LawKind::kTriangular, true},
    {"gaussian", "gaussian", LawKind::kGaussian, false},
    {"gaussian_matched", "gaussian_matched", LawKind::kGaussianMatched, false},
    {"uniform", "uniform", LawKind::kUniform, true},
    {"truncated_gaussian", "truncated_gaussian", LawKind::kTruncatedGaussian, true},
    {"beta", "beta", LawKind::kBeta, true},
    {"raised_cosine", "raised_cosine", LawKind::kRaisedCosine, true},
};

const LawEntry& EntryOf(LawKind kind) {
  for (const auto& entry : kLaws) {
    if (entry.kind == kind) return entry;
  }
  throw std::logic_error("perturbation law without a kLaws row");
}

// a law's name or its method's
const LawEntry* Find(std::string_view name) {
  for (const auto& entry : kLaws) {
    if (name == entry.name || name == entry.method) return &entry;
  }
  return nullptr;
}

double LogBeta(double a, double b) { return std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b); }

// Lentz's method for the continued fraction of I_x(a, b); converges fast for x < (a+1)/(a+b+2)
double IncompleteBetaFraction(double x, double a, double b) {
  constexpr double kTiny = 1e-300;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 500; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < 1e-16) break;
  }
  return h;
}

double Polynomial(const double* coef, int n, double x) {
  double y = coef[n - 1];
  for (int i = n - 2; i >= 0; --i) y = y * x + coef[i];
  return y;
}

}  // namespace

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double InverseNormalCdf(double p) {
  // Wichura (1988), algorithm AS241 PPND16
  static constexpr double kA[] = {3.3871328727963666080e0,  1.3314166789178437745e+2,
                                  1.9715909503065514427e+3, 1.3731693765509461125e+4,
                                  4.5921953931549871457e+4, 6.7265770927008700853e+4,
                                  3.3430575583588128105e+4, 2.5090809287301226727e+3};
  static constexpr double kB[] = {1.0,
                                  4.2313330701600911252e+1,
                                  6.8718700749205790830e+2,
                                  5.3941960214247511077e+3,
                                  2.1213794301586595867e+4,
                                  3.9307895800092710610e+4,
                                  2.8729085735721942674e+4,
                                  5.2264952788528545610e+3};
  static constexpr double kC[] = {1.42343711074968357734e0,  4.63033784615654529590e0,
                                  5.76949722146069140550e0,  3.64784832476320460504e0,
                                  1.27045825245236838258e0,  2.41780725177450611770e-1,
                                  2.27238449892691845833e-2, 7.74545014278341407640e-4};
  static constexpr double kD[] = {1.0,
                                  2.05319162663775882187e0,
                                  1.67638483018380384940e0,
                                  6.89767334985100004550e-1,
                                  1.48103976427480074590e-1,
                                  1.51986665636164571966e-2,
                                  5.47593808499534494600e-4,
                                  1.05075007164441684324e-9};
  static constexpr double kE[] = {6.65790464350110377720e0,  5.46378491116411436990e0,
                                  1.78482653991729133580e0,  2.96560571828504891230e-1,
                                  2.65321895265761230930e-2, 1.24266094738807843860e-3,
                                  2.71155556874348757815e-5, 2.01033439929228813265e-7};
  static constexpr double kF[] = {1.0,
                                  5.99832206555887937690e-1,
                                  1.36929880922735805310e-1,
                                  1.48753612908506148525e-2,
                                  7.86869131145613259100e-4,
                                  1.84631831751005468180e-5,
                                  1.42151175831644588870e-7,
                                  2.04426310338993978564e-15};
  if (!(p > 0.0 && p < 1.0)) {
    if (p == 0.0) return -HUGE_VAL;
    if (p == 1.0) return HUGE_VAL;
    return std::nan("");
  }
  const double q = p - 0.5;
  if (std::fabs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q * Polynomial(kA, 8, r) / Polynomial(kB, 8, r);
  }
  double r = q < 0.0 ? p : 1.0 - p;
  r = std::sqrt(-std::log(r));
  double x;
  if (r <= 5.0) {
    r -= 1.6;
    x = Polynomial(kC, 8, r) / Polynomial(kD, 8, r);
  } else {
    r -= 5.0;
    x = Polynomial(kE, 8, r) / Polynomial(kF, 8, r);
  }
  return q < 0.0 ? -x : x;
}

double RegularizedIncompleteBeta(double x, double a, double b) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front = a * std::log(x) + b * std::log1p(-x) - LogBeta(a, b);
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return std::exp(log_front) * IncompleteBetaFraction(x, a, b) / a;
  }
  return 1.0 - std::exp(log_front) * IncompleteBetaFraction(1.0 - x, b, a) / b;
}

PerturbationLaw::PerturbationLaw(LawKind kind, LawParams params) : kind_(kind), params_(params) {
  switch (kind_) {
    case LawKind::kTriangular:
    case LawKind::kGaussianMatched:
      variance_ = 1.0 / 6.0;
      break;
    case LawKind::kGaussian:
      variance_ = 1.0;
      break;
    case LawKind::kUniform:
      variance_ = 1.0 / 3.0;
      break;
    case LawKind::kTruncatedGaussian: {
      const double s = params_.truncated_std;
      if (!(s > 0.0) || !std::isfinite(s)) {
        throw UsageError("truncated_gaussian: truncated_std must be a positive number, got " +
                         std::to_string(s));
      }
      const double b = 1.0 / s;
      tg_lo_ = NormalCdf(-b);
      tg_mass_ = std::erf(b / std::numbers::sqrt2);
      const double phi_b = std::exp(-0.5 * b * b) / std::sqrt(2.0 * std::numbers::pi);
      variance_ = s * s * (1.0 - 2.0 * b * phi_b / tg_mass_);
      break;
    }
    case LawKind::kBeta: {
      const double a = params_.beta_alpha;
      if (!(a > 0.0) || !std::isfinite(a)) {
        throw UsageError("beta: beta_alpha must be a positive number, got " + std::to_string(a));
      }
      beta_log_norm_ = (2.0 * a - 1.0) * std::numbers::ln2 + LogBeta(a, a);
      variance_ = 1.0 / (2.0 * a + 1.0);
      break;
    }
    case LawKind::kRaisedCosine:
      variance_ = 1.0 / 3.0 - 2.0 / (std::numbers::pi * std::numbers::pi);
      break;
  }
}

PerturbationLaw PerturbationLaw::FromName(std::string_view name, LawParams params) {
  if (const LawEntry* entry = Find(name)) return PerturbationLaw(entry->kind, params);
  std::vector<std::string> valid = MethodNames();
  for (const auto& entry : kLaws) {
    if (std::string_view(entry.name) != entry.method) valid.emplace_back(entry.name);
  }
  throw UsageError("unknown perturbation law '" + std::string(name) +
                   "' (valid: " + JoinedNames(valid) + ")");
}

std::vector<std::string> PerturbationLaw::Names() {
  std::vector<std::string> names;
  for (const auto& entry : kLaws) names.emplace_back(entry.name);
  return names;
}

std::vector<std::string> PerturbationLaw::MethodNames() {
  std::vector<std::string> names;
  for (const auto& entry : kLaws) names.emplace_back(entry.method);
  return names;
}

std::optional<std::string> PerturbationLaw::MethodOf(std::string_view name) {
  if (const LawEntry* entry = Find(name)) return entry->method;
  return std::nullopt;
}

std::string PerturbationLaw::name() const { return EntryOf(kind_).name; }

std::string PerturbationLaw::method() const { return EntryOf(kind_).method; }

bool PerturbationLaw::bounded() const { return EntryOf(kind_).bounded; }

double PerturbationLaw::Density(double u) const {
  if (bounded() && std::fabs(u) > 1.0) return 0.0;
  switch (kind_) {
    case LawKind::kTriangular:
      return 1.0 - std::fabs(u);
    case LawKind::kGaussian:
      return std::exp(-0.5 * u * u) / std::sqrt(2.0 * std::numbers::pi);
    case LawKind::kGaussianMatched:
      return std::exp(-3.0 * u * u) * std::sqrt(3.0 / std::numbers::pi);
    case LawKind::kUniform:
      return 0.5;
    case LawKind::kTruncatedGaussian: {
      const double s = params_.truncated_std;
      const double z = u / s;
      return std::exp(-0.5 * z * z) / (std::sqrt(2.0 * std::numbers::pi) * s * tg_mass_);
    }
    case LawKind::kBeta:
      return std::exp((params_.beta_alpha - 1.0) * std::log1p(-u * u) - beta_log_norm_);
    case LawKind::kRaisedCosine:
      return 0.5 * (1.0 + std::cos(std::numbers::pi * u));
  }
  return 0.0;
}

double PerturbationLaw::Cdf(double u) const {
  if (bounded()) {
    if (u <= -1.0) return 0.0;
    if (u >= 1.0) return 1.0;
  }
  switch (kind_) {
    case LawKind::kTriangular:
      return u < 0.0 ? 0.5 * (1.0 + u) * (1.0 + u) : 1.0 - 0.5 * (1.0 - u) * (1.0 - u);
    case LawKind::kGaussian:
      return NormalCdf(u);
    case LawKind::kGaussianMatched:
      return NormalCdf(u * std::sqrt(6.0));
    case LawKind::kUniform:
      return 0.5 * (u + 1.0);
    case LawKind::kTruncatedGaussian:
      return std::clamp((NormalCdf(u / params_.truncated_std) - tg_lo_) / tg_mass_, 0.0, 1.0);
    case LawKind::kBeta:
      return RegularizedIncompleteBeta(0.5 * (1.0 + u), params_.beta_alpha, params_.beta_alpha);
    case LawKind::kRaisedCosine:
      return 0.5 * (1.0 + u + std::sin(std::numbers::pi * u) / std::numbers::pi);
  }
  return 0.0;
}

}  // namespace tdes
