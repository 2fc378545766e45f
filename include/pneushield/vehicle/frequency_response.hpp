#pragma once
// Frequency-domain response of the finalized train to uncorrelated track components (README "Frequency domain"):
//   G_y(f) = sum_k |H_k(f)|^2 G_k(f),  H_k(f) = sum_j H_{y,u(j,k)}(jw) exp(-jw tau_j)
// with tau_j the delay of wheelset j behind the leading one. Two paths: modal (eigendecomposition of each
// decoupled block's first-order system, reused over all frequencies; delays applied as dense products over
// frequency chunks) and direct (Z(w) q = (F0 + jw F1) u with the ports' dynamic stiffness, one dense LU per
// frequency). Ports with a `dynamic_stiffness` (describing function) need the direct path, or the modal
// low-rank path: the model without them modal, their forces a correction of rank r (the dimension of
// their deflections' span, 3 per joint for a windshield's subunits), one r x r solve per frequency.
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pneushield/vehicle/linear_model.hpp"

namespace pneushield::vehicle {

// One-sided temporal PSD of a track component at f (m^2/Hz or rad^2/Hz).
using InputPsd = std::function<double(TrackComponent component, double frequency_Hz)>;

// f_min, f_min + df, ..., up to f_max (included when on the grid to 1e-9 df).
std::vector<double> FrequencyGrid(double f_min_Hz, double f_max_Hz, double df_Hz);

// auto: modal unless a port has dynamic_stiffness (then direct). kModalLowRank: as modal without such ports;
// with them, it needs their deflections free of track inputs (else direct).
enum class ResponseMethod { kAuto, kModal, kDirect, kModalLowRank };

struct ResponseSpectra {
  std::vector<double> frequency_Hz;
  std::vector<std::string> outputs, units;
  Eigen::MatrixXd psd;      // frequencies x outputs, one-sided ((m/s^2)^2/Hz, ...)
  std::vector<double> rms;  // sqrt of the trapezoid integral over the whole grid
  ResponseMethod method = ResponseMethod::kModal;
  int OutputIndex(const std::string& name) const;  // -1 when absent
};

class FrequencyResponse {
 public:
  // outputs: indices into model.outputs. The model is copied (the direct path needs its matrices).
  FrequencyResponse(const LinearTrainModel& model, const std::vector<int>& outputs,
                    ResponseMethod method = ResponseMethod::kAuto);
  ~FrequencyResponse();
  FrequencyResponse(FrequencyResponse&&) noexcept;
  FrequencyResponse& operator=(FrequencyResponse&&) noexcept;

  ResponseMethod method() const;
  // H_{y,u}(jw): outputs x inputs, no delays.
  Eigen::MatrixXcd Transfer(double frequency_Hz) const;
  // H_k(f) with the delays: outputs x 3 (alignment, vertical, cross_level).
  Eigen::MatrixXcd ComponentTransfer(double frequency_Hz) const;
  ResponseSpectra Spectra(const std::vector<double>& frequencies_Hz, const InputPsd& input_psd) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Outputs by name; InputError naming an unknown output and listing none (they are many).
ResponseSpectra ComputeResponseSpectra(const LinearTrainModel& model, const std::vector<std::string>& outputs,
                                       const std::vector<double>& frequencies_Hz, const InputPsd& input_psd,
                                       ResponseMethod method = ResponseMethod::kAuto);

// sqrt(integral psd df), trapezoid rule on the grid.
double TrapezoidRms(const std::vector<double>& frequencies_Hz, const Eigen::VectorXd& psd);

// Transmissibility as a ratio of response spectra: psd_ratio = G_num/G_den, amplitude_ratio = sqrt of it.
struct Transmissibility {
  std::string label;  // "T1.bogie1.primary_lateral"
  std::string numerator, denominator;
  std::vector<double> psd_ratio, amplitude_ratio;
};
Transmissibility TransmissibilityOf(const ResponseSpectra& spectra, const std::string& numerator,
                                    const std::string& denominator, const std::string& label = "");
// Per car and bogie: primary (leading axlebox of the bogie -> bogie frame) and secondary (bogie frame ->
// carbody floor above the bogie), lateral and vertical: (label, numerator, denominator).
struct TransmissibilityPair {
  std::string label, numerator, denominator;
};
std::vector<TransmissibilityPair> DefaultTransmissibilityPairs(const LinearTrainModel& model);

}  // namespace pneushield::vehicle
