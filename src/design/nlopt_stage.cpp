#include <nlopt.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>

#include "design/nlopt_stage_impl.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield::design_internal {
namespace {

bool Listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string ResultName(nlopt::result r) {
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(r));
  return name ? Lower(name) : "unknown";
}

nlopt::algorithm AlgorithmFromName(const std::string& name) {
  const nlopt_algorithm a = nlopt_algorithm_from_string(name.c_str());
  PNEUSHIELD_CHECK(static_cast<int>(a) >= 0) << "unknown NLopt algorithm " << name;
  return static_cast<nlopt::algorithm>(a);
}

}  // namespace

const std::vector<std::string>& GlobalAlgorithmNames() {
  static const std::vector<std::string> names = {"GN_DIRECT_L",  "GN_DIRECT",   "GN_DIRECT_L_RAND", "GN_CRS2_LM",
                                                 "GN_MLSL_LDS",  "GN_MLSL",     "GN_ISRES",         "GN_ESCH"};
  return names;
}

const std::vector<std::string>& LocalAlgorithmNames() {
  static const std::vector<std::string> names = {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA",
                                                 "LN_NEWUOA_BOUND", "LN_PRAXIS"};
  return names;
}

bool StageSettings::IsValid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!Listed(GlobalAlgorithmNames(), algorithm) && !Listed(LocalAlgorithmNames(), algorithm))
    return fail("unknown algorithm " + algorithm);
  if ((algorithm == "GN_MLSL" || algorithm == "GN_MLSL_LDS") && !Listed(LocalAlgorithmNames(), local_algorithm))
    return fail(algorithm + " needs a local algorithm");
  if (max_evaluations < 1) return fail("max_evaluations must be >= 1");
  return true;
}

StageResult RunNloptStage(const StageSettings& settings, const std::function<double(const std::vector<double>&)>& f,
                          std::vector<double> x0) {
  std::string why;
  PNEUSHIELD_CHECK(settings.IsValid(&why)) << why;
  const unsigned n = static_cast<unsigned>(x0.size());
  PNEUSHIELD_CHECK(n >= 1);
  for (double& u : x0) u = std::min(1.0, std::max(0.0, u));

  nlopt::srand(static_cast<unsigned long>(settings.seed));
  nlopt::opt opt(AlgorithmFromName(settings.algorithm), n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(settings.max_evaluations);
  if (settings.xtol_rel > 0.0) opt.set_xtol_rel(settings.xtol_rel);
  if (settings.xtol_abs > 0.0) opt.set_xtol_abs(settings.xtol_abs);
  if (settings.ftol_rel > 0.0) opt.set_ftol_rel(settings.ftol_rel);
  if (settings.ftol_abs > 0.0) opt.set_ftol_abs(settings.ftol_abs);
  if (std::isfinite(settings.stop_value)) opt.set_stopval(settings.stop_value);
  if (settings.initial_step > 0.0) opt.set_initial_step(settings.initial_step);
  if (settings.algorithm == "GN_MLSL" || settings.algorithm == "GN_MLSL_LDS") {
    nlopt::opt local(AlgorithmFromName(settings.local_algorithm), n);
    if (settings.xtol_rel > 0.0) local.set_xtol_rel(settings.xtol_rel);
    if (settings.ftol_rel > 0.0) local.set_ftol_rel(settings.ftol_rel);
    if (settings.ftol_abs > 0.0) local.set_ftol_abs(settings.ftol_abs);
    opt.set_local_optimizer(local);
  }

  struct Context {
    const std::function<double(const std::vector<double>&)>* f;
    std::exception_ptr error;
    int evaluations = 0;
    std::vector<double> x;
  } context{&f, nullptr, 0, std::vector<double>(n)};

  // Raw-pointer objective (no copy of x into a vector per call beyond the one we need).
  auto objective = [](unsigned dim, const double* x, double* grad, void* data) -> double {
    auto* c = static_cast<Context*>(data);
    (void)grad;  // derivative-free algorithms only
    if (c->error) throw nlopt::forced_stop();
    ++c->evaluations;
    std::copy(x, x + dim, c->x.begin());
    try {
      const double value = (*c->f)(c->x);
      return std::isnan(value) ? HUGE_VAL : value;
    } catch (const nlopt::roundoff_limited&) {
      throw;  // NLopt's own signal: becomes status roundoff_limited
    } catch (...) {
      c->error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  opt.set_min_objective(objective, &context);

  StageResult result;
  result.x = x0;
  double value = HUGE_VAL;
  try {
    result.status = ResultName(opt.optimize(result.x, value));
  } catch (const nlopt::roundoff_limited&) {
    result.status = "roundoff_limited";
    result.roundoff_limited = true;
  } catch (const nlopt::forced_stop&) {
    if (context.error) std::rethrow_exception(context.error);
    result.status = "forced_stop";
  } catch (const std::invalid_argument& error) {
    if (context.error) std::rethrow_exception(context.error);
    throw InternalError(std::string("NLopt rejected the arguments of ") + settings.algorithm + ": " + error.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::runtime_error& error) {
    // NLOPT_FAILURE: a generic failure; the points evaluated so far stay usable.
    if (context.error) std::rethrow_exception(context.error);
    result.status = "failure";
  }
  if (context.error) std::rethrow_exception(context.error);
  result.evaluations = context.evaluations;
  result.value = value;
  return result;
}

}  // namespace pneushield::design_internal
