#include "pneushield/vehicle/statistical_linearization.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/contact/conicity.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/model/subunit.hpp"
#include "pneushield/vehicle/multibody_builder.hpp"

namespace pneushield::vehicle {
namespace {

using Cd = std::complex<double>;

// A grid amplitude's index when log10(X/reference)*per_decade is this close to an integer: the node
// itself, not an interpolation with a round-off weight.
constexpr double kNodeSnap = 1e-9;
// The equivalent conicity's amplitude is kept inside the geometry table (EN 15302 needs the turning
// points in it) and above the table's resolution.
constexpr double kMinConicityAmplitude_m = 2e-4, kConicityTableShare = 0.8;
// Under-relaxation when the largest change grows from one iteration to the next (an oscillation).
constexpr double kMinRelaxation = 0.25;

// The elements the iteration linearises, found in the model by their elements and roles.
struct Elements {
  std::vector<int> subunit_ports, damper_ports;
  struct Wheelset {
    int body = -1, y_dof = -1, alignment = -1, wheel_rail = -1;  // wheel_rail: index into model.wheel_rail
  };
  std::vector<Wheelset> wheelsets;
};

Elements FindElements(const LinearTrainModel& model) {
  Elements e;
  for (int p = 0; p < static_cast<int>(model.ports.size()); ++p) {
    const ForceElement* element = model.ports[p].element.get();
    if (dynamic_cast<const Subunit*>(element)) e.subunit_ports.push_back(p);
    if (const auto* d = dynamic_cast<const MaxwellDamper*>(element))
      if (d->params().law == DamperLaw::kBilinear) e.damper_ports.push_back(p);
  }
  for (int b : model.BodiesOf(BodyKind::kWheelset)) {
    Elements::Wheelset w;
    w.body = b;
    w.y_dof = model.DofIndex(model.bodies[b].name + ".y");
    w.alignment = model.FindInput(model.bodies[b].role.wheelset, TrackComponent::kAlignment);
    for (int i = 0; i < static_cast<int>(model.wheel_rail.size()); ++i)
      if (model.wheel_rail[i].body == b) w.wheel_rail = i;
    if (w.y_dof >= 0) e.wheelsets.push_back(w);
  }
  return e;
}

bool TabulatedGeometry(const TrainParams& params) {
  return params.contact.geometry != ContactGeometryKind::kConical && params.contact.delta_r;
}

double ConicityAt(const TrainParams& params, double amplitude_m) {
  const ContactParams& c = params.contact;
  contact::ConicityOptions options;
  options.nominal_rolling_radius_m = c.nominal_rolling_radius_m.value_or(params.wheelset.wheel_radius_m);
  options.contact_distance_m =
      c.geometry == ContactGeometryKind::kProfiles ? 2.0 * params.wheelset.half_gauge_m : c.contact_distance_m;
  const double y_max = std::min(-c.delta_r->y_m.front(), c.delta_r->y_m.back());
  const double a = std::clamp(amplitude_m, kMinConicityAmplitude_m, kConicityTableShare * y_max);
  return contact::EquivalentConicity(*c.delta_r, a, contact::ConicityMethod::kEn15302, options);
}

// The state the next model is built from: small-signal (no sigmas yet) or the sigmas of a response.
struct Sigmas {
  bool small_signal = true;
  std::vector<double> stroke, velocity, lateral;
};

Sigmas SigmasOf(const StatisticalResult& r) {
  Sigmas s;
  s.small_signal = false;
  for (const auto& x : r.subunits) s.stroke.push_back(x.stroke_sigma_m);
  for (const auto& x : r.dampers) s.velocity.push_back(x.velocity_sigma_m_per_s);
  for (const auto& x : r.wheelsets) s.lateral.push_back(x.lateral_sigma_m);
  return s;
}

class Iteration {
 public:
  Iteration(const TrainParams& params, const LinearTrainModel& model, const InputPsd& psd,
            const StatisticalOptions& options, DescribingFunctionCache* cache)
      : params_(params), model_(model), psd_(psd), options_(options), elements_(FindElements(model)) {
    if (!cache && !elements_.subunit_ports.empty()) {
      DescribingFunctionOptions df;
      df.f_min_Hz = options.f_min_Hz;
      df.f_max_Hz = options.f_max_Hz;
      own_cache_ = std::make_unique<DescribingFunctionCache>(params.intercar.windshield.subunit,
                                                             params.intercar.windshield.ambient, df,
                                                             options.describing_nodes_per_decade);
      cache = own_cache_.get();
    }
    cache_ = cache;
    grid_ = FrequencyGrid(options.f_min_Hz, options.f_max_Hz, options.df_Hz);
  }

  // The model linearised at s, with the iteration's outputs appended (their indices in *outputs).
  LinearTrainModel Linearize(const Sigmas& s, StatisticalResult* r, std::vector<int>* outputs) {
    LinearTrainModel m = model_;
    r->subunits.clear();
    r->dampers.clear();
    r->wheelsets.clear();
    for (std::size_t i = 0; i < elements_.subunit_ports.size(); ++i) {
      Port& p = m.ports[elements_.subunit_ports[i]];
      LinearizedSubunit u;
      u.port = p.name;
      if (!s.small_signal) u.stroke_sigma_m = s.stroke[i];
      std::optional<double> amplitude = options_.fixed_windshield_amplitude_m;
      if (!amplitude && !s.small_signal) amplitude = std::sqrt(2.0) * s.stroke[i];
      if (amplitude) {
        u.amplitude_m = *amplitude;
        SetDescribingFunction(cache_->At(*amplitude), &p);
      }
      r->subunits.push_back(u);
    }
    for (std::size_t i = 0; i < elements_.damper_ports.size(); ++i) {
      Port& p = m.ports[elements_.damper_ports[i]];
      const MaxwellDamperParams& d = dynamic_cast<const MaxwellDamper&>(*p.element).params();
      LinearizedDamper u;
      u.port = p.name;
      u.velocity_sigma_m_per_s = s.small_signal ? 0.0 : s.velocity[i];
      u.equivalent_damping_Ns_per_m = BilinearEquivalentDamping(d.damping_Ns_per_m, d.post_blowoff_damping_Ns_per_m,
                                                                d.blowoff_velocity_m_per_s, u.velocity_sigma_m_per_s);
      if (!s.small_signal) p.linear = MaxwellLinearization(u.equivalent_damping_Ns_per_m, d.series_stiffness_N_per_m);
      r->dampers.push_back(u);
    }
    const bool tabulated = TabulatedGeometry(params_);
    const double sign = m.travel == TravelDirection::kForward ? 1.0 : -1.0;
    for (std::size_t i = 0; i < elements_.wheelsets.size(); ++i) {
      const Elements::Wheelset& w = elements_.wheelsets[i];
      LinearizedWheelset u;
      u.body = m.bodies[w.body].name;
      u.lateral_sigma_m = s.small_signal ? 0.0 : s.lateral[i];
      u.conicity = params_.contact.geometry == ContactGeometryKind::kConical ? params_.contact.conicity
                                                                             : params_.contact.profile_conicity;
      if (tabulated && !s.small_signal && w.wheel_rail >= 0) {
        WheelRailPort& wr = m.wheel_rail[w.wheel_rail];
        const ContactLaw old = wr.linear;
        u.conicity = ConicityAt(params_, std::sqrt(2.0) * u.lateral_sigma_m);
        // The conicity enters K and F0 through the yaw moment of the rolling-radius difference and, when
        // on, the gravitational stiffness (proportional to it): add the change of both.
        const double dkc = sign * 2.0 * old.f11_N * old.half_contact_distance_m * (u.conicity - old.conicity) /
                           old.wheel_radius_m;
        const double dkg =
            old.conicity > 0.0 ? old.gravitational_stiffness_N_per_m * (u.conicity / old.conicity - 1.0) : 0.0;
        m.K.noalias() += wr.yaw_row * (dkc * wr.y_row).transpose() + wr.y_row * (dkg * wr.y_row).transpose();
        if (wr.alignment_input >= 0) m.F0.col(wr.alignment_input) += dkc * wr.yaw_row + dkg * wr.y_row;
        wr.linear.conicity = u.conicity;
        wr.linear.gravitational_stiffness_N_per_m += dkg;
      }
      r->wheelsets.push_back(u);
    }
    // Outputs: each subunit's and damper's deflection, each wheelset's y - y_track.
    outputs->clear();
    auto add = [&](const std::string& name, const Eigen::VectorXd& a, const Eigen::VectorXd& g) {
      OutputChannel ch;
      ch.name = "statistical." + name;
      ch.unit = "m";
      ch.displacement_map = a.transpose();
      ch.input_map = g.transpose();
      outputs->push_back(static_cast<int>(m.outputs.size()));
      m.outputs.push_back(std::move(ch));
    };
    for (int p : elements_.subunit_ports) add(m.ports[p].name, m.ports[p].a, m.ports[p].g);
    for (int p : elements_.damper_ports) add(m.ports[p].name, m.ports[p].a, m.ports[p].g);
    for (const auto& w : elements_.wheelsets) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(m.DofCount()), g = Eigen::VectorXd::Zero(m.InputCount());
      a(w.y_dof) = 1.0;
      if (w.alignment >= 0) g(w.alignment) = -1.0;
      add(m.bodies[w.body].name, a, g);
    }
    return m;
  }

  // The response's sigmas at the linearisation of *r (its models filled).
  Sigmas Respond(const Sigmas& at, StatisticalResult* r) {
    std::vector<int> outputs;
    LinearTrainModel m = Linearize(at, r, &outputs);
    const ResponseMethod method = at.small_signal && !options_.fixed_windshield_amplitude_m ? ResponseMethod::kAuto
                                                                                             : options_.method;
    const ResponseSpectra spectra = FrequencyResponse(m, outputs, method).Spectra(grid_, psd_);
    Sigmas s;
    s.small_signal = false;
    int column = 0;
    for (std::size_t i = 0; i < elements_.subunit_ports.size(); ++i) s.stroke.push_back(spectra.rms[column++]);
    for (std::size_t i = 0; i < elements_.damper_ports.size(); ++i) {
      // Dashpot velocity from the deflection: v = F/c with F = K_M(jw) d, |K_M/c|^2 = w^2 ks^2/(ks^2 + w^2 c^2).
      const Port& p = m.ports[elements_.damper_ports[i]];
      const double c = r->dampers[i].equivalent_damping_Ns_per_m;
      const double ks = dynamic_cast<const MaxwellDamper&>(*p.element).params().series_stiffness_N_per_m;
      Eigen::VectorXd weighted(grid_.size());
      for (std::size_t f = 0; f < grid_.size(); ++f) {
        const double w = 2.0 * M_PI * grid_[f];
        weighted(f) = spectra.psd(f, column) * w * w * ks * ks / (ks * ks + w * w * c * c);
      }
      s.velocity.push_back(TrapezoidRms(grid_, weighted));
      ++column;
    }
    for (std::size_t i = 0; i < elements_.wheelsets.size(); ++i) s.lateral.push_back(spectra.rms[column++]);
    m.outputs.resize(model_.outputs.size());
    r->eigen_model = m;
    for (int p : elements_.subunit_ports) {
      Port& port = r->eigen_model.ports[p];
      if (!port.dynamic_stiffness) continue;
      port.linear = ZenerFit(port.dynamic_stiffness, options_.eigen_fit_low_Hz, options_.eigen_fit_high_Hz);
      port.dynamic_stiffness = nullptr;
      port.describing_function = nullptr;
    }
    r->frequency_model = std::move(m);
    return s;
  }

  // Largest relative change of any sigma that drives a linearisation (conical wheelsets' do not).
  double Change(const Sigmas& a, const Sigmas& b) const {
    double change = 0.0;
    auto over = [&](const std::vector<double>& x, const std::vector<double>& y) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double scale = std::max(std::abs(x[i]), std::abs(y[i]));
        if (scale > 0.0) change = std::max(change, std::abs(x[i] - y[i]) / scale);
      }
    };
    if (!options_.fixed_windshield_amplitude_m) over(a.stroke, b.stroke);
    over(a.velocity, b.velocity);
    if (TabulatedGeometry(params_)) over(a.lateral, b.lateral);
    return change;
  }

  static void Store(const Sigmas& s, StatisticalResult* r) {
    // The response's sigmas beside the linearisation they came from (amplitude, c_eq, conicity).
    for (std::size_t i = 0; i < r->subunits.size(); ++i) r->subunits[i].stroke_sigma_m = s.stroke[i];
    for (std::size_t i = 0; i < r->dampers.size(); ++i) r->dampers[i].velocity_sigma_m_per_s = s.velocity[i];
    for (std::size_t i = 0; i < r->wheelsets.size(); ++i) r->wheelsets[i].lateral_sigma_m = s.lateral[i];
  }

  const StatisticalOptions& options() const { return options_; }

 private:
  const TrainParams& params_;
  const LinearTrainModel& model_;
  InputPsd psd_;
  StatisticalOptions options_;
  Elements elements_;
  std::unique_ptr<DescribingFunctionCache> own_cache_;
  DescribingFunctionCache* cache_ = nullptr;
  std::vector<double> grid_;
};

Sigmas Relaxed(const Sigmas& from, const Sigmas& to, double alpha) {
  Sigmas s = to;
  if (from.small_signal) return s;
  auto mix = [&](const std::vector<double>& a, std::vector<double>* b) {
    for (std::size_t i = 0; i < a.size(); ++i) (*b)[i] = a[i] + alpha * ((*b)[i] - a[i]);
  };
  mix(from.stroke, &s.stroke);
  mix(from.velocity, &s.velocity);
  mix(from.lateral, &s.lateral);
  return s;
}

}  // namespace

double BilinearEquivalentDamping(double c1, double c2, double v0, double sigma) {
  if (!(sigma > 0.0)) return c1;
  return c2 + (c1 - c2) * std::erf(v0 / (std::sqrt(2.0) * sigma));
}

DescribingFunctionCache::DescribingFunctionCache(const SubunitParams& subunit, const Ambient& ambient,
                                                 const DescribingFunctionOptions& options, int nodes_per_decade,
                                                 double reference_amplitude_m)
    : subunit_(subunit), ambient_(ambient), options_(options), per_decade_(nodes_per_decade),
      reference_m_(reference_amplitude_m) {
  PNEUSHIELD_CHECK(nodes_per_decade >= 1 && reference_amplitude_m > 0.0) << nodes_per_decade << " " << reference_amplitude_m;
}

std::shared_ptr<const DescribingFunction> DescribingFunctionCache::Node(int k) {
  auto it = nodes_.find(k);
  if (it != nodes_.end()) return it->second;
  DescribingFunctionOptions o = options_;
  o.amplitude_m = k == 0 ? reference_m_ : reference_m_ * std::pow(10.0, static_cast<double>(k) / per_decade_);
  auto node = std::make_shared<const DescribingFunction>(SubunitDescribingFunction(subunit_, ambient_, o));
  if (!node->ok())
    throw NumericalError("statistical linearisation: describing function at " + FormatNumber(o.amplitude_m) +
                         " m: " + node->message);
  nodes_.emplace(k, node);
  return node;
}

DescribingFunctionBlend DescribingFunctionCache::At(double amplitude_m) {
  PNEUSHIELD_CHECK(amplitude_m > 0.0 && std::isfinite(amplitude_m)) << "amplitude " << amplitude_m;
  const double x = std::clamp(amplitude_m, kMinAmplitude_m, kMaxAmplitude_m);
  const double position = std::log10(x / reference_m_) * per_decade_;
  const double nearest = std::round(position);
  if (std::abs(position - nearest) < kNodeSnap) {
    std::shared_ptr<const DescribingFunction> node = Node(static_cast<int>(nearest));
    return DescribingFunctionBlend(node, node, 0.0);
  }
  const int k = static_cast<int>(std::floor(position));
  std::shared_ptr<const DescribingFunction> lo = Node(k), hi = Node(k + 1);
  return DescribingFunctionBlend(lo, hi, position - k);
}

PortLinearization ZenerFit(const std::function<Cd(double)>& stiffness, double f_low, double f_high) {
  constexpr int kFrequencies = 11, kTaus = 241;
  std::vector<double> w(kFrequencies);
  std::vector<Cd> k(kFrequencies);
  for (int i = 0; i < kFrequencies; ++i) {
    const double f = f_low * std::pow(f_high / f_low, static_cast<double>(i) / (kFrequencies - 1));
    w[i] = 2.0 * M_PI * f;
    k[i] = stiffness(f);
  }
  // For each tau the law is linear in (K_lo, dK): least squares on Re and Im, relative to |K*|; tau on a
  // log grid over four decades around the band (the best one, then K_lo, dK >= 0).
  double best = INFINITY, best_lo = std::abs(k.front()), best_dk = 0.0, best_tau = 1.0;
  const double tau_mid = 1.0 / (2.0 * M_PI * std::sqrt(f_low * f_high));
  for (int j = 0; j < kTaus; ++j) {
    const double tau = tau_mid * std::pow(10.0, -2.0 + 4.0 * j / (kTaus - 1));
    Eigen::Matrix2d n = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (int i = 0; i < kFrequencies; ++i) {
      const Cd phi = Cd(0.0, w[i] * tau) / Cd(1.0, w[i] * tau);
      const double s = 1.0 / std::max(std::abs(k[i]), 1e-300);
      const Eigen::Vector2d re(s, s * phi.real()), im(0.0, s * phi.imag());
      n += re * re.transpose() + im * im.transpose();
      rhs += re * (s * k[i].real()) + im * (s * k[i].imag());
    }
    Eigen::Vector2d x = n.ldlt().solve(rhs);
    x = x.cwiseMax(0.0);
    double residual = 0.0;
    for (int i = 0; i < kFrequencies; ++i) {
      const Cd phi = Cd(0.0, w[i] * tau) / Cd(1.0, w[i] * tau);
      residual += std::norm((x(0) + x(1) * phi - k[i]) / std::abs(k[i]));
    }
    if (residual < best) {
      best = residual;
      best_lo = x(0);
      best_dk = x(1);
      best_tau = tau;
    }
  }
  PortLinearization law;
  law.stiffness = best_lo;
  if (best_dk > 0.0) {
    const PortLinearization branch = MaxwellLinearization(best_dk * best_tau, best_dk);
    law.A = branch.A;
    law.B = branch.B;
    law.C = branch.C;
  }
  return law;
}

StatisticalResult StatisticalStep(const TrainParams& params, const LinearTrainModel& model, const InputPsd& input_psd,
                                  const StatisticalOptions& options, const StatisticalResult& at,
                                  DescribingFunctionCache* cache) {
  Iteration it(params, model, input_psd, options, cache);
  const Sigmas from = SigmasOf(at);
  StatisticalResult r;
  const Sigmas next = it.Respond(from, &r);
  r.iterations = 1;
  r.max_relative_change = it.Change(from, next);
  r.converged = r.max_relative_change < options.tolerance;
  Iteration::Store(next, &r);
  return r;
}

StatisticalResult StatisticalLinearization(const TrainParams& params, const LinearTrainModel& model,
                                           const InputPsd& input_psd, const StatisticalOptions& options,
                                           DescribingFunctionCache* cache) {
  Iteration it(params, model, input_psd, options, cache);
  StatisticalResult r;
  Sigmas at, next;  // small-signal
  double alpha = 1.0, previous_change = INFINITY;
  for (int k = 1; k <= options.max_iterations; ++k) {
    StatisticalResult step;
    next = it.Respond(at, &step);
    const double change = at.small_signal ? INFINITY : it.Change(at, next);
    r.frequency_model = std::move(step.frequency_model);
    r.eigen_model = std::move(step.eigen_model);
    r.subunits = std::move(step.subunits);
    r.dampers = std::move(step.dampers);
    r.wheelsets = std::move(step.wheelsets);
    r.iterations = k;
    r.max_relative_change = change;
    if (change < options.tolerance) {
      // The response at the converged linearisation: report its sigmas (within the tolerance of `at`).
      Iteration::Store(next, &r);
      r.converged = true;
      return r;
    }
    if (change >= previous_change) alpha = std::max(kMinRelaxation, 0.5 * alpha);
    previous_change = change;
    at = Relaxed(at, next, alpha);
  }
  Iteration::Store(next, &r);
  r.converged = false;
  r.message = "no convergence in " + std::to_string(options.max_iterations) + " iterations (largest relative change " +
              FormatSignificant(r.max_relative_change, 3) + ", tolerance " + FormatNumber(options.tolerance) + ")";
  return r;
}

}  // namespace pneushield::vehicle
