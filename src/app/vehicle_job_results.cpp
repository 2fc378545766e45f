#include "vehicle_job_results.hpp"

#include <algorithm>
#include <cmath>

namespace pneushield::vehicle_job {

std::vector<TransmissibilityCurve> TransmissibilityOf(const CaseResult& c, const TrainChannels& channels) {
  std::vector<TransmissibilityCurve> out;
  for (const TransmissibilityChannels& t : channels.transmissibility) {
    auto add = [&](const std::map<std::string, vehicle::Spectrum>& spectra, const char* method) {
      const auto in_p = spectra.find(t.axlebox), mid = spectra.find(t.frame), out_s = spectra.find(t.floor);
      if (in_p == spectra.end() || mid == spectra.end() || out_s == spectra.end()) return;
      TransmissibilityCurve curve{t.car, t.bogie, t.direction, method, {}, {}, {}};
      const std::size_t stride = PsdTableStride(mid->second.f_Hz.size());
      for (std::size_t i = 0; i < mid->second.f_Hz.size(); i += stride) {
        const double f = mid->second.f_Hz[i];
        if (f <= 0.0) continue;
        const double gi = in_p->second.psd[i], gm = mid->second.psd[i], go = out_s->second.psd[i];
        curve.f_Hz.push_back(f);
        curve.primary.push_back(gi > 0 ? std::sqrt(gm / gi) : NAN);
        curve.secondary.push_back(gm > 0 ? std::sqrt(go / gm) : NAN);
      }
      out.push_back(std::move(curve));
    };
    add(c.fd.psd, "frequency_domain");
    add(c.td.spectra, "time_domain");
  }
  return out;
}

double Lookup(const std::map<std::string, double>& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? NAN : it->second;
}

const CaseResult* HighestSpeedCase(const std::vector<CaseResult>& cases, int variant,
                                   const std::function<bool(const CaseResult&)>& has) {
  const CaseResult* best = nullptr;
  for (const CaseResult& c : cases)
    if (c.variant == variant && (!has || has(c)) && (!best || c.speed_km_h > best->speed_km_h)) best = &c;
  return best;
}

}  // namespace pneushield::vehicle_job
