#include "pneushield/model/subunit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

bool Fail(std::string* why, const std::string& key, double value, const std::string& rule) {
  if (why) *why = key + " = " + FormatNumber(value) + ": " + rule;
  return false;
}

// A bellow squeezed below this fraction of its volume is outside the model (and would make the
// integrator crawl towards a singularity): the state is reported as out of domain.
constexpr double kMinimumVolumeFraction = 0.01;

// Validates before any member is built from the parameters.
const SubunitParams& Validated(const SubunitParams& params, const Ambient& ambient) {
  std::string why;
  if (!ambient.IsValid(&why) || !params.IsValid(&why)) throw InputError(why);
  return params;
}

}  // namespace

bool Ambient::IsValid(std::string* why) const {
  if (!(pressure_Pa > 0.0) || !std::isfinite(pressure_Pa))
    return Fail(why, "windshield.ambient.pressure_Pa", pressure_Pa, "must be > 0");
  if (!(temperature_K > 0.0) || !std::isfinite(temperature_K))
    return Fail(why, "windshield.ambient.temperature_K", temperature_K, "must be > 0");
  return true;
}

bool SubunitParams::IsValid(std::string* why) const {
  const std::string p = "windshield.subunit.";
  auto positive = [&](const char* name, double v) {
    return (v > 0.0 && std::isfinite(v)) ? true : Fail(why, p + name, v, "must be > 0");
  };
  if (!positive("main_volume_m3", main_volume_m3)) return false;
  if (!positive("aux_volume_m3", aux_volume_m3)) return false;
  if (!positive("effective_area_m2", effective_area_m2)) return false;
  if (!positive("orifice_diameter_m", orifice_diameter_m)) return false;
  if (!std::isfinite(effective_area_slope_m))
    return Fail(why, p + "effective_area_slope_m", effective_area_slope_m, "must be finite");
  if (!(discharge_coefficient > 0.0 && discharge_coefficient <= 1.0))
    return Fail(why, p + "discharge_coefficient", discharge_coefficient, "must be in (0, 1]");
  if (!(polytropic_exponent >= 1.0 && polytropic_exponent <= 1.67))
    return Fail(why, p + "polytropic_exponent", polytropic_exponent,
                "must be in [1, 1.67] (1 isothermal, 1.4 adiabatic air)");
  if (!(charge_gauge_pressure_Pa > -1e5 && std::isfinite(charge_gauge_pressure_Pa)))
    return Fail(why, p + "charge_gauge_pressure_Pa", charge_gauge_pressure_Pa,
                "must keep the absolute charge pressure > 0");
  const double r_c = CriticalPressureRatio(GasProperties{}.heat_capacity_ratio);
  if (!(laminar_pressure_ratio > r_c && laminar_pressure_ratio < 1.0))
    return Fail(why, p + "laminar_pressure_ratio", laminar_pressure_ratio,
                "must lie in (r_c, 1) = (" + FormatNumber(std::round(r_c * 1e5) / 1e5) + ", 1)");
  if (!(refill_time_constant_s >= 0.0) || !std::isfinite(refill_time_constant_s))
    return Fail(why, p + "refill_time_constant_s", refill_time_constant_s, "must be >= 0 (0 = sealed)");
  return true;
}

Subunit::Subunit(const SubunitParams& params, const Ambient& ambient, const GasProperties& gas)
    : params_(Validated(params, ambient)),
      ambient_(ambient),
      gas_(gas),
      flow_function_(gas.heat_capacity_ratio, params.laminar_pressure_ratio) {
  if (!(ambient.pressure_Pa + params.charge_gauge_pressure_Pa > 0.0))
    throw InputError("windshield.subunit.charge_gauge_pressure_Pa = " +
                     FormatNumber(params.charge_gauge_pressure_Pa) +
                     ": absolute charge pressure must be > 0");
  p0_ = ambient.pressure_Pa + params.charge_gauge_pressure_Pa;
  va0_ = params.main_volume_m3;
  vb_ = params.aux_volume_m3;
  ae0_ = params.effective_area_m2;
  slope_ = params.effective_area_slope_m;
  n_ = params.polytropic_exponent;
  r_ = gas.gas_constant_J_per_kgK;
  t0_ = ambient.temperature_K;
  temperature_exponent_ = (n_ - 1.0) / n_;
  const double area = M_PI * 0.25 * params.orifice_diameter_m * params.orifice_diameter_m;
  const double cd_area = params.orifice_open ? params.discharge_coefficient * area : 0.0;
  flow_prefactor_ = cd_area * std::pow(p0_, 0.5 * temperature_exponent_) / std::sqrt(r_ * t0_);
  flow_scale_ = cd_area / std::sqrt(r_ * t0_);
  exponent_is_k_ = n_ == gas.heat_capacity_ratio;
  if (params.refill_time_constant_s > 0.0) {
    // tau_s = Rs*(Ca + Cb), Ci = Vi/(n*R*T0)
    const double capacitance = (va0_ + vb_) / (n_ * r_ * t0_);
    refill_conductance_ = capacitance / params.refill_time_constant_s;
  } else {
    refill_conductance_ = 0.0;
  }
  charged_mass_ = p0_ * (va0_ + vb_) / (r_ * t0_);
}

double Subunit::Temperature(double p) const { return t0_ * std::pow(p / p0_, temperature_exponent_); }

double Subunit::SmallSignalConductance() const {
  return flow_prefactor_ * std::pow(p0_, -0.5 * temperature_exponent_) * flow_function_.laminar_value() /
         (1.0 - flow_function_.laminar_pressure_ratio());
}

void Subunit::UpstreamFlow(double p_up, double p_down, double* q, double* dq_dup, double* dq_ddown) const {
  // q = C * Pu^beta * Psi(Pd/Pu), beta = 1 - e/2 (the upstream temperature is polytropic in Pu).
  const double beta = 1.0 - 0.5 * temperature_exponent_;
  const double ratio = p_down / p_up;
  const double psi = flow_function_.Value(ratio);
  const double dpsi = flow_function_.Slope(ratio);
  const double pu_beta = std::pow(p_up, beta);
  *q = flow_prefactor_ * pu_beta * psi;
  const double scale = flow_prefactor_ * pu_beta / p_up;
  *dq_dup = scale * (beta * psi - ratio * dpsi);
  *dq_ddown = scale * dpsi;
}

double Subunit::UpstreamFlowValue(double p_up, double p_down) const {
  // The flow of UpstreamFlow, the same operations, without the slope (the right-hand side's hot path).
  const double beta = 1.0 - 0.5 * temperature_exponent_;
  return flow_prefactor_ * std::pow(p_up, beta) * flow_function_.Value(p_down / p_up);
}

double Subunit::OrificeMassFlow(double pa, double pb) const {
  return pa >= pb ? UpstreamFlowValue(pa, pb) : -UpstreamFlowValue(pb, pa);
}

void Subunit::OrificeMassFlowDerivatives(double pa, double pb, double* dq_dpa, double* dq_dpb) const {
  double q, d_up, d_down;
  if (pa >= pb) {
    UpstreamFlow(pa, pb, &q, &d_up, &d_down);
    *dq_dpa = d_up;
    *dq_dpb = d_down;
  } else {
    UpstreamFlow(pb, pa, &q, &d_up, &d_down);
    *dq_dpa = -d_down;
    *dq_dpb = -d_up;
  }
}

std::vector<std::string> Subunit::StateNames() const { return {"pressure_a_Pa", "pressure_b_Pa"}; }

void Subunit::EquilibriumState(double x0, double* state) const {
  if (sealed()) {
    // Both chambers at one pressure holding the charged mass at stroke x0.
    const double p = p0_ * std::pow((va0_ + vb_) / (MainVolume(x0) + vb_), n_);
    state[0] = state[1] = p - p0_;
  } else {
    state[0] = state[1] = 0.0;  // the supply holds P0 in the static state
  }
}

bool Subunit::Derivatives(double x, double x_dot, const double* state, double* state_dot) const {
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  const double va = MainVolume(x);
  if (!(pa > 0.0) || !(pb > 0.0) || !(va > kMinimumVolumeFraction * va0_)) return false;
  const double ta = Temperature(pa);
  const double tb = Temperature(pb);
  const double q = OrificeMassFlow(pa, pb);
  const double q_supply = refill_conductance_ * (p0_ - pa);
  // dVa/dt = -Ae(x)*x_dot
  state_dot[0] = n_ / va * (r_ * ta * (q_supply - q) + pa * EffectiveArea(x) * x_dot);
  state_dot[1] = n_ / vb_ * (r_ * tb * q);
  return std::isfinite(state_dot[0]) && std::isfinite(state_dot[1]);
}

bool Subunit::StateJacobian(double x, double x_dot, const double* state, double* jac) const {
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  const double va = MainVolume(x);
  if (!(pa > 0.0) || !(pb > 0.0) || !(va > 0.0)) return false;
  const double ta = Temperature(pa);
  const double tb = Temperature(pb);
  // The flow and its slopes from one evaluation (the values of OrificeMassFlow and its derivatives).
  double q, dq_dpa, dq_dpb, dq_dup, dq_ddown;
  if (pa >= pb) {
    UpstreamFlow(pa, pb, &q, &dq_dup, &dq_ddown);
    dq_dpa = dq_dup;
    dq_dpb = dq_ddown;
  } else {
    UpstreamFlow(pb, pa, &q, &dq_dup, &dq_ddown);
    q = -q;
    dq_dpa = -dq_ddown;
    dq_dpb = -dq_dup;
  }
  ChamberJacobian(pa, pb, va, ta, tb, q, dq_dpa, dq_dpb, EffectiveArea(x) * x_dot, jac);
  return true;
}

void Subunit::ChamberJacobian(double pa, double pb, double va, double ta, double tb, double q, double dq_dpa,
                              double dq_dpb, double area_rate, double* jac) const {
  const double e = temperature_exponent_;
  const double q_supply = refill_conductance_ * (p0_ - pa);
  jac[0] = n_ / va * (r_ * (e * ta / pa) * (q_supply - q) + r_ * ta * (-refill_conductance_ - dq_dpa) + area_rate);
  jac[1] = n_ / va * (-r_ * ta * dq_dpb);
  jac[2] = n_ / vb_ * r_ * tb * dq_dpa;
  jac[3] = n_ / vb_ * r_ * ((e * tb / pb) * q + tb * dq_dpb);
}

bool Subunit::DerivativesAndJacobian(double x, double x_dot, const double* state, double* state_dot,
                                     double* jac, double* state_dot_at_rest) const {
  // Three powers per call, two when n = k: the polytropic temperatures and r^(1/k) of the flow
  // function (then r^(1/k) = r^(1 - e) = r Tu/Td); the upstream Pu^(1 - e/2) follows from the upstream
  // temperature.
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  const double va = MainVolume(x);
  if (!(pa > 0.0) || !(pb > 0.0) || !(va > kMinimumVolumeFraction * va0_)) return false;
  const double e = temperature_exponent_;
  const double ta_rel = std::pow(pa / p0_, e);
  const double tb_rel = std::pow(pb / p0_, e);
  const double ta = t0_ * ta_rel;
  const double tb = t0_ * tb_rel;
  const bool forward = pa >= pb;
  const double p_up = forward ? pa : pb;
  const double ratio = (forward ? pb : pa) / p_up;
  double psi, dpsi;
  if (exponent_is_k_)
    flow_function_.ValueAndSlopeFromRoot(ratio, ratio * (forward ? ta_rel / tb_rel : tb_rel / ta_rel), &psi, &dpsi);
  else
    flow_function_.ValueAndSlope(ratio, &psi, &dpsi);
  const double flow_per_psi = flow_scale_ * p_up / std::sqrt(forward ? ta_rel : tb_rel);
  const double q_up = flow_per_psi * psi;
  const double q = forward ? q_up : -q_up;
  const double q_supply = refill_conductance_ * (p0_ - pa);
  const double ae = EffectiveArea(x);
  const double rest0 = n_ / va * (r_ * ta * (q_supply - q));
  state_dot[0] = rest0 + n_ / va * (pa * ae * x_dot);
  state_dot[1] = n_ / vb_ * (r_ * tb * q);
  if (!std::isfinite(state_dot[0]) || !std::isfinite(state_dot[1])) return false;
  if (state_dot_at_rest) {
    state_dot_at_rest[0] = rest0;
    state_dot_at_rest[1] = state_dot[1];
  }
  if (!jac) return true;
  const double beta = 1.0 - 0.5 * e;
  const double scale = flow_per_psi / p_up;
  const double dq_dup = scale * (beta * psi - ratio * dpsi);
  const double dq_ddown = scale * dpsi;
  const double dq_dpa = forward ? dq_dup : -dq_ddown;
  const double dq_dpb = forward ? dq_ddown : -dq_dup;
  ChamberJacobian(pa, pb, va, ta, tb, q, dq_dpa, dq_dpb, ae * x_dot, jac);
  return true;
}

double Subunit::Force(double x, const double* state) const {
  const double pa = p0_ + state[0];
  return (pa - ambient_.pressure_Pa) * EffectiveArea(x) - (p0_ - ambient_.pressure_Pa) * ae0_;
}

std::vector<double> Subunit::AbsoluteTolerances(double atol_Pa) const { return {atol_Pa, atol_Pa}; }

double Subunit::GasMass(double x, const double* state) const {
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  return pa * MainVolume(x) / (r_ * Temperature(pa)) + pb * vb_ / (r_ * Temperature(pb));
}

bool Subunit::StateFromShooting(double x0, const double* z, double* state, double* dstate_dz) const {
  if (!sealed()) {
    state[0] = z[0];
    state[1] = z[1];
    dstate_dz[0] = 1.0;
    dstate_dz[1] = 0.0;
    dstate_dz[2] = 0.0;
    dstate_dz[3] = 1.0;
    return true;
  }
  // Chamber b holds whatever the charged mass leaves after chamber a.
  const double pa = p0_ + z[0];
  const double va = MainVolume(x0);
  if (!(pa > 0.0) || !(va > 0.0)) return false;
  const double mass_a = pa * va / (r_ * Temperature(pa));
  const double mass_b = charged_mass_ - mass_a;
  if (!(mass_b > 0.0)) return false;
  const double pb = p0_ * std::pow(mass_b * r_ * t0_ / (vb_ * p0_), n_);
  state[0] = z[0];
  state[1] = pb - p0_;
  dstate_dz[0] = 1.0;
  dstate_dz[1] = -(mass_a * pb) / (mass_b * pa);  // dPb/dPa along constant total mass
  return true;
}

void Subunit::ShootingFromState(const double* state, double* z) const {
  z[0] = state[0];
  if (!sealed()) z[1] = state[1];
}

double Subunit::ThrottlePressureRatio(const double* state) const {
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  return pa >= pb ? pb / pa : pa / pb;
}

void Subunit::ChamberPressures(const double* state, double* pa, double* pb) const {
  *pa = p0_ + state[0];
  *pb = p0_ + state[1];
}

namespace {
// Column order of the subunit's parameter derivatives (Subunit::ParameterNames()).
enum SubunitParameterIndex {
  kMainVolume,
  kAuxVolume,
  kEffectiveArea,
  kEffectiveAreaSlope,
  kOrificeDiameter,
  kDischargeCoefficient,
  kPolytropicExponent,
  kChargePressure,
  kRefillTimeConstant,
  kSubunitParameterCount
};

// Derivatives of the intermediate quantities of the right-hand side with respect to one parameter.
struct Partials {
  double n = 0, va = 0, vb = 0, ae = 0, pa = 0, pb = 0, ta = 0, tb = 0, q = 0, q_supply = 0;
};
}  // namespace

std::vector<std::string> Subunit::ParameterNames() const {
  return {"main_volume_m3",       "aux_volume_m3",         "effective_area_m2",
          "effective_area_slope_m", "orifice_diameter_m",  "discharge_coefficient",
          "polytropic_exponent",  "charge_gauge_pressure_Pa", "refill_time_constant_s"};
}

bool Subunit::DerivativesParameterJacobian(double x, double x_dot, const double* state, double* jac) const {
  const double pa = p0_ + state[0];
  const double pb = p0_ + state[1];
  const double va = MainVolume(x);
  if (!(pa > 0.0) || !(pb > 0.0) || !(va > 0.0)) return false;
  const double ae = EffectiveArea(x);
  const double ta = Temperature(pa);
  const double tb = Temperature(pb);
  const double q = OrificeMassFlow(pa, pb);
  double dq_dpa, dq_dpb;
  OrificeMassFlowDerivatives(pa, pb, &dq_dpa, &dq_dpb);
  const double q_supply = refill_conductance_ * (p0_ - pa);
  const double e = temperature_exponent_;
  const double de_dn = 1.0 / (n_ * n_);
  const double pu = std::max(pa, pb);
  const double a0 = r_ * ta * (q_supply - q) + pa * ae * x_dot;  // state_dot[0] = n/va * a0
  const double b1 = r_ * tb * q;                                   // state_dot[1] = n/vb * b1
  for (int k = 0; k < kSubunitParameterCount; ++k) {
    Partials d;
    switch (k) {
      case kMainVolume:
        d.va = 1.0;
        if (refill_conductance_ > 0.0) d.q_supply = q_supply / (va0_ + vb_);
        break;
      case kAuxVolume:
        d.vb = 1.0;
        if (refill_conductance_ > 0.0) d.q_supply = q_supply / (va0_ + vb_);
        break;
      case kEffectiveArea:
        d.va = -x;
        d.ae = 1.0;
        break;
      case kEffectiveAreaSlope:
        d.va = -0.5 * x * x;
        d.ae = x;
        break;
      case kOrificeDiameter:
        d.q = 2.0 * q / params_.orifice_diameter_m;
        break;
      case kDischargeCoefficient:
        d.q = q / params_.discharge_coefficient;
        break;
      case kPolytropicExponent:
        // T = T0 (p/P0)^e, e = (n-1)/n; q ~ (pu/P0)^(-e/2) at fixed pressures; 1/Rs ~ 1/n.
        d.n = 1.0;
        d.ta = ta * std::log(pa / p0_) * de_dn;
        d.tb = tb * std::log(pb / p0_) * de_dn;
        d.q = -0.5 * q * std::log(pu / p0_) * de_dn;
        d.q_supply = -q_supply / n_;
        break;
      case kChargePressure:
        // P0, Pa and Pb move together (the state is P - P0); q carries P0^(e/2) explicitly.
        d.pa = 1.0;
        d.pb = 1.0;
        d.ta = e * ta * (1.0 / pa - 1.0 / p0_);
        d.tb = e * tb * (1.0 / pb - 1.0 / p0_);
        d.q = dq_dpa + dq_dpb + 0.5 * e * q / p0_;
        break;
      case kRefillTimeConstant:
        if (refill_conductance_ > 0.0) d.q_supply = -q_supply / params_.refill_time_constant_s;
        break;
    }
    const double da0 = r_ * d.ta * (q_supply - q) + r_ * ta * (d.q_supply - d.q) + d.pa * ae * x_dot +
                       pa * d.ae * x_dot;
    const double db1 = r_ * (d.tb * q + tb * d.q);
    jac[k] = d.n / va * a0 - n_ * d.va / (va * va) * a0 + n_ / va * da0;
    jac[kSubunitParameterCount + k] = d.n / vb_ * b1 - n_ * d.vb / (vb_ * vb_) * b1 + n_ / vb_ * db1;
  }
  for (int i = 0; i < 2 * kSubunitParameterCount; ++i)
    if (!std::isfinite(jac[i])) return false;
  return true;
}

bool Subunit::ForceParameterGradient(double x, const double* state, double* gradient) const {
  // F = (Pa - Patm)*Ae(x) - (P0 - Patm)*Ae0 with Pa = P0 + state[0].
  const double pa = p0_ + state[0];
  for (int k = 0; k < kSubunitParameterCount; ++k) gradient[k] = 0.0;
  gradient[kEffectiveArea] = state[0];
  gradient[kEffectiveAreaSlope] = (pa - ambient_.pressure_Pa) * x;
  gradient[kChargePressure] = slope_ * x;
  return true;
}

bool Subunit::ShootingStateParameterJacobian(double x0, const double* z, double* jac) const {
  for (int i = 0; i < 2 * kSubunitParameterCount; ++i) jac[i] = 0.0;
  if (!sealed()) return true;  // the state is z itself
  // Pb - P0 from the charged mass: mass_b = M - mass_a, Pb = P0*u^n, u = mass_b*R*T0/(Vb*P0).
  const double pa = p0_ + z[0];
  const double va = MainVolume(x0);
  if (!(pa > 0.0) || !(va > 0.0)) return false;
  const double ta = Temperature(pa);
  const double mass_a = pa * va / (r_ * ta);
  const double mass_b = charged_mass_ - mass_a;
  if (!(mass_b > 0.0)) return false;
  const double u = mass_b * r_ * t0_ / (vb_ * p0_);
  const double un = std::pow(u, n_);
  const double e = temperature_exponent_;
  for (int k = 0; k < kSubunitParameterCount; ++k) {
    double d_p0 = 0, d_pa = 0, d_va = 0, d_va0 = 0, d_vb = 0, d_ta_rel = 0, d_n = 0;
    switch (k) {
      case kMainVolume: d_va0 = 1.0; d_va = 1.0; break;
      case kAuxVolume: d_vb = 1.0; break;
      case kEffectiveArea: d_va = -x0; break;
      case kEffectiveAreaSlope: d_va = -0.5 * x0 * x0; break;
      case kPolytropicExponent:
        d_n = 1.0;
        d_ta_rel = std::log(pa / p0_) / (n_ * n_);
        break;
      case kChargePressure:
        d_p0 = 1.0;
        d_pa = 1.0;
        d_ta_rel = e * (1.0 / pa - 1.0 / p0_);
        break;
      default: break;
    }
    const double d_mass_total = charged_mass_ * (d_p0 / p0_ + (d_va0 + d_vb) / (va0_ + vb_));
    const double d_mass_a = mass_a * (d_pa / pa + d_va / va - d_ta_rel);
    const double d_mass_b = d_mass_total - d_mass_a;
    const double d_u = u * (d_mass_b / mass_b - d_vb / vb_ - d_p0 / p0_);
    jac[kSubunitParameterCount + k] = d_p0 * (un - 1.0) + p0_ * un * (d_n * std::log(u) + n_ * d_u / u);
  }
  return true;
}

void Subunit::ForceStateGradient(double x, const double*, double* gradient) const {
  gradient[0] = EffectiveArea(x);
  gradient[1] = 0.0;
}

void ForceElement::ForceStateGradient(double x, const double* state, double* gradient) const {
  const int n = StateSize();
  std::vector<double> probe(state, state + n);
  for (int i = 0; i < n; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(state[i]));
    probe[static_cast<std::size_t>(i)] = state[i] + h;
    const double up = Force(x, probe.data());
    probe[static_cast<std::size_t>(i)] = state[i] - h;
    const double down = Force(x, probe.data());
    probe[static_cast<std::size_t>(i)] = state[i];
    gradient[i] = (up - down) / (2.0 * h);
  }
}

bool ForceElement::DerivativesAndJacobian(double x, double x_dot, const double* state, double* state_dot,
                                          double* jacobian, double* state_dot_at_rest) const {
  if (!Derivatives(x, x_dot, state, state_dot)) return false;
  if (jacobian && !StateJacobian(x, x_dot, state, jacobian)) return false;
  return !state_dot_at_rest || Derivatives(x, 0.0, state, state_dot_at_rest);
}

void ForceElement::ChamberPressures(const double*, double* pa, double* pb) const {
  *pa = std::numeric_limits<double>::quiet_NaN();
  *pb = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace pneushield
