#include "fit_samples.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"
#include "pneushield/fit/fit_problem.hpp"
#include "pneushield/fit/uncertainty.hpp"

namespace pneushield {

namespace fs = std::filesystem;

// The fit's config file; its errors name the key that points at it and the file.
FitConfig LoadFitConfig(const fs::path& file, const std::string& key, bool with_data) {
  try {
    FitConfig f;
    f.config = LoadExperiment(file);
    if (f.config.kind != "fit") throw InputError("kind = \"" + f.config.kind + "\": must be a fit config");
    if (f.config.model != ModelFamily::kWindshield)
      throw InputError("model = \"" + ToString(f.config.model) + "\": the fitted parameters are carried to a windshield");
    f.spec = ParseFitSpec(f.config);
    if (with_data) {
      if (f.config.data.is_null()) throw InputError("data: required for kind \"fit\"");
      f.data = ParseDataSection(f.config.data, "data");
    }
    return f;
  } catch (const InputError& error) {
    throw InputError(key + " (" + file.string() + "): " + error.what());
  }
}

std::string CoordinateName(const FreeParameter& p) { return p.log_scale ? "ln(" + p.name + ")" : p.name + "/scale"; }

// From fit.json and the config.resolved.json of its run.
FitSource ReadFitResult(const std::string& fit_json, const std::string& section) {
  FitSource f;
  FitConfig c = LoadFitConfig(fs::path(fit_json).parent_path() / "config.resolved.json", section + ".fit_result", false);
  f.config = std::move(c.config);
  f.spec = std::move(c.spec);
  const nlohmann::json j = ReadJsonFile(fit_json);
  const std::string where = section + ".fit_result = \"" + fit_json + "\": ";
  try {
    const auto& cov = j.at("covariance");
    if (!cov.at("available").get<bool>() || cov.value("rank_deficient", false))
      throw InputError(where + "the fit's covariance is not available or rank deficient (" +
                       cov.value("message", std::string()) + "): nothing to propagate");
    const std::size_t p = f.spec.free.size();
    const auto& matrix = cov.at("matrix");
    if (matrix.size() != p) throw InputError(where + "covariance.matrix is not " + std::to_string(p) + " x " + std::to_string(p));
    for (std::size_t a = 0; a < p; ++a) {
      const FreeParameter& free = f.spec.free[a];
      if (cov.at("coordinates").at(a).get<std::string>() != CoordinateName(free))
        throw InputError(where + "covariance.coordinates[" + std::to_string(a) + "] is not " + CoordinateName(free));
      f.values.push_back(j.at("parameters").at(free.name).at("value").get<double>());
      for (std::size_t b = 0; b < p; ++b) f.covariance.push_back(matrix.at(a).at(b).get<double>());
    }
    f.rms_residual_N = j.at("rms_residual_N").get<double>();
    const double count = j.at("residual_count").get<double>();
    f.independent_fraction = std::min(1.0, j.at("effective_points").get<double>() / count);
    f.conditions = static_cast<int>(j.at("conditions").size());
    f.phase_points = static_cast<int>(std::lround(count / f.conditions));
    f.converged = j.at("solver").at("converged").get<bool>();
    for (const auto& file : j.at("data_files")) f.data_files.push_back(file.get<std::string>());
  } catch (const nlohmann::json::exception& error) {
    throw InputError(where + "not a fit.json written by a fit run (" + error.what() + ")");
  }
  return f;
}

// Runs the fit config in-process, as `pneushield fit` would (without its outputs).
FitSource RunFit(const std::string& fit_config, const std::string& section, int threads) {
  FitSource f;
  FitConfig c = LoadFitConfig(fit_config, section + ".fit_experiment", true);
  f.config = std::move(c.config);
  f.spec = std::move(c.spec);
  f.spec.options.threads = threads;  // the fit's result does not depend on it
  const DataSection& data = c.data;
  std::vector<FitCondition> conditions;
  for (const PreprocessedLoop& loop : LoadMeasuredLoops(data, threads)) conditions.push_back(MakeFitCondition(loop, f.spec.weights));
  const FitResult result = FitParameters(f.spec.model, f.spec.free, conditions, f.spec.options);
  if (!result.covariance_available || result.covariance_rank_deficient)
    throw NumericalError(section + ".fit_experiment: the fit's covariance is not available or rank deficient (" +
                         result.covariance_message + "): nothing to propagate");
  for (const auto& p : result.parameters) f.values.push_back(p.value);
  f.covariance = result.covariance;
  f.rms_residual_N = result.rms_residual_N;
  f.independent_fraction = std::min(1.0, result.effective_points / static_cast<double>(result.residual_count));
  f.conditions = static_cast<int>(conditions.size());
  f.phase_points = static_cast<int>(conditions.front().size());
  f.converged = result.converged;
  f.data_files = data.files;
  return f;
}

std::vector<std::vector<double>> FittedParameterSamples(const FitSource& fit, int count, std::uint64_t seed,
                                                        double covariance_scale) {
  const std::vector<FreeParameter>& free = fit.spec.free;
  const int np = static_cast<int>(free.size());
  std::vector<double> mean(static_cast<std::size_t>(np));
  for (int k = 0; k < np; ++k) mean[k] = free[k].ToFitted(fit.values[k]);
  const std::vector<double> cholesky = CholeskyFactor(fit.covariance, np);
  if (cholesky.empty()) throw NumericalError("the fit's covariance is not positive definite: nothing to sample");
  std::vector<double> scaled = cholesky;
  for (double& v : scaled) v *= std::sqrt(covariance_scale);
  const std::vector<std::vector<double>> fitted = CorrelatedSamples(mean, scaled, LatinHypercubeNormal(np, count, seed));
  std::vector<std::vector<double>> out;
  for (const std::vector<double>& u : fitted) {
    std::vector<double> values(static_cast<std::size_t>(np));
    for (int k = 0; k < np; ++k) values[k] = free[k].FromFitted(u[k]);
    out.push_back(values);
  }
  return out;
}

WindshieldParams WithFittedValues(const WindshieldParams& windshield, const std::vector<FreeParameter>& free,
                                  const std::vector<double>& values) {
  const FitModel model{ModelFamily::kWindshield, windshield, {}};
  return WithValues(model, free, values).windshield;
}

}  // namespace pneushield
