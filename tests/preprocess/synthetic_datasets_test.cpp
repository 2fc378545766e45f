// The shipped synthetic rig records: their measured metrics (after preprocessing) must match the
// generating model's own noise-free characteristics (truth/model_characteristics.csv) within the
// tolerance the sensor noise explains.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pneushield/io/measurement_csv.hpp"
#include "pneushield/preprocess/loop_preprocess.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

void CheckDataset(const std::string& name, const std::string& prefix) {
  const std::filesystem::path dir = std::filesystem::path(PNEUSHIELD_SOURCE_DIR) / "datasets" / name;
  const Table truth = ReadCsvFile(dir / "truth/model_characteristics.csv");
  const std::size_t f_col = truth.ColumnIndex("frequency_Hz"), a_col = truth.ColumnIndex("amplitude_m");
  const std::size_t k_col = truth.ColumnIndex("k_storage_N_per_m"), c_col = truth.ColumnIndex("c_eq_Ns_per_m");
  int checked = 0;
  for (const auto& row : truth.rows) {
    const double f = std::get<double>(row[f_col]), x = std::get<double>(row[a_col]);
    char file[128];
    std::snprintf(file, sizeof file, "%s%gmm_%gHz.csv", prefix.c_str(), x * 1e3, f);
    const Measurement m = ReadMeasurementCsv((dir / file).string(), {});
    const PreprocessedLoop loop = PreprocessMeasurement(m, PreprocessOptions{});
    // First-harmonic coefficients from N noisy samples carry sigma*sqrt(2/N); 5 sigma, plus 0.3 %
    // for what noise does to the transient detection and drift fit.
    const double samples = loop.cycles_used * loop.sample_rate_Hz / loop.frequency_Hz;
    const double sigma_k = loop.force_noise_N * std::sqrt(2.0 / samples) / x;
    const double omega = 2 * M_PI * f;
    const double k_true = std::get<double>(row[k_col]), c_true = std::get<double>(row[c_col]);
    EXPECT_NEAR(loop.frequency_Hz, f, 1e-4 * f) << file;
    EXPECT_NEAR(loop.amplitude_m, x, 2e-3 * x) << file;
    EXPECT_NEAR(loop.metrics.k_storage, k_true, 5 * sigma_k + 3e-3 * std::abs(k_true)) << file;
    EXPECT_NEAR(loop.metrics.c_eq, c_true, 5 * sigma_k / omega + 3e-3 * std::abs(c_true)) << file;
    EXPECT_FALSE(loop.reversed) << file;
    ++checked;
  }
  EXPECT_EQ(checked, 24);
}

TEST(SyntheticDatasets, InterCarDamperMetricsMatchTheGeneratingModel) {
  CheckDataset("intercar-damper-synthetic", "damper_");
}

TEST(SyntheticDatasets, SubunitPrototypeMetricsMatchTheGeneratingModel) {
  CheckDataset("subunit-prototype-synthetic", "subunit_");
}

}  // namespace
}  // namespace pneushield
