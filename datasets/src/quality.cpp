#include "wmrid/datasets/quality.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

#include "wmrid/datasets/csv.hpp"

namespace wmrid {
namespace {

constexpr double kGapSteps = 1.5;          // a step longer than this many median steps is a gap
constexpr std::size_t kSaturationRun = 3;  // samples at the extreme value that count as saturation
constexpr std::size_t kMinLevels = 5;      // distinct non-zero values needed to judge quantization
constexpr int kMaxDivisor = 8;             // the step sought is at least the smallest gap / 8

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

QualitySpan Span(const QualityInput& in, std::size_t first, std::size_t last) {
  QualitySpan s;
  s.first = first;
  s.last = last;
  s.first_label = in.label[first];
  s.last_label = in.label[last];
  s.t_first_s = in.t_s[first];
  s.t_last_s = in.t_s[last];
  return s;
}

// Runs of consecutive samples for which `pred` holds, at least `min_len` long.
template <typename Pred>
std::vector<QualitySpan> Runs(const QualityInput& in, std::size_t min_len, Pred pred) {
  std::vector<QualitySpan> out;
  const std::size_t n = in.value.size();
  for (std::size_t i = 0; i < n;) {
    if (!pred(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && pred(j + 1)) ++j;
    if (j - i + 1 >= min_len) out.push_back(Span(in, i, j));
    i = j + 1;
  }
  return out;
}

// The step through `ref` refined by least squares over the values within 10, then 40 steps of
// it, then all (a step off by a little drifts off the lattice far away); off-lattice values do
// not pull. Returns the fraction of `values` on the refined lattice (within a fifth of a step).
double FitLattice(const std::vector<double>& values, double ref, double* step) {
  for (const double reach : {10.0, 40.0, static_cast<double>(INFINITY)}) {
    double num = 0, den = 0;
    for (double v : values) {
      const double r = (v - ref) / *step, k = std::round(r);
      if (std::abs(k) > reach || k == 0 || std::abs(r - k) > 0.1) continue;
      num += k * (v - ref);
      den += k * k;
    }
    if (den > 0) *step = num / den;
  }
  if (!(*step > 0)) return 0;
  std::size_t on = 0;
  for (double v : values) {
    const double r = (v - ref) / *step;
    if (std::abs(r - std::round(r)) <= 0.2) ++on;
  }
  return static_cast<double>(on) / static_cast<double>(values.size());
}

void Quantization(const std::vector<double>& values, ChannelQuality* q) {
  std::vector<double> u = values;
  std::sort(u.begin(), u.end());
  u.erase(std::unique(u.begin(), u.end()), u.end());
  q->distinct_values = u.size();
  std::vector<double> nz;
  for (double v : values) {
    if (v != 0) nz.push_back(v);
  }
  u.erase(std::remove(u.begin(), u.end(), 0.0), u.end());
  if (u.size() < kMinLevels) return;  // any step dividing a few gaps would fit: no verdict
  double smallest = INFINITY;
  for (std::size_t i = 1; i < u.size(); ++i) smallest = std::min(smallest, u[i] - u[i - 1]);
  std::map<double, std::size_t> count;
  for (double v : nz) ++count[v];
  double ref = nz.front();
  std::size_t best = 0;
  for (const auto& [v, n] : count) {
    if (n > best) best = n, ref = v;
  }
  // The coarsest lattice through the commonest value with a step of the smallest gap / m that
  // holds 90 % of the non-zero samples (rare off-lattice values: spikes, a clamp, do not count).
  for (int m = 1; m <= kMaxDivisor; ++m) {
    double step = smallest / m;
    if ((u.back() - u.front()) / step > 1e5) return;
    if (FitLattice(nz, ref, &step) >= 0.9) {
      q->quantized = true;
      q->quantization_step = step;
      return;
    }
  }
}

// The wheel speed of `side` from the channels: a wheel_speed channel, else differences of a
// wheel_angle channel (each speed stamped at the later sample).
const QualityInput* FindWheel(const std::vector<QualityInput>& all, const std::string& side, QualityInput* derived) {
  for (const auto& c : all) {
    if (c.quantity == "wheel_speed" && c.side == side) return &c;
  }
  for (const auto& c : all) {
    if (c.quantity == "wheel_angle" && c.side == side && c.t_s.size() >= 2) {
      *derived = QualityInput{};
      derived->column = c.column;
      derived->source = c.source;
      derived->label_name = c.label_name;
      for (std::size_t i = 1; i < c.t_s.size(); ++i) {
        derived->t_s.push_back(c.t_s[i]);
        derived->value.push_back((c.value[i] - c.value[i - 1]) / (c.t_s[i] - c.t_s[i - 1]));
        derived->label.push_back(c.label[i]);
      }
      return derived;
    }
  }
  return nullptr;
}

std::string Time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", t);
  return buf;
}

std::string Where(const QualitySpan& s, const std::string& label_name) {
  std::ostringstream os;
  if (s.first == s.last) {
    os << label_name << " " << s.first_label << " (t " << Time(s.t_first_s) << " s)";
  } else {
    os << label_name << "s " << s.first_label << "-" << s.last_label << " (t " << Time(s.t_first_s) << "-"
       << Time(s.t_last_s) << " s, " << (s.last - s.first + 1) << " samples)";
  }
  return os.str();
}

std::string SpanList(const std::vector<QualitySpan>& spans, const std::string& label_name, std::size_t max_spans) {
  std::string out;
  for (std::size_t i = 0; i < spans.size() && i < max_spans; ++i) out += (i ? "; " : "") + Where(spans[i], label_name);
  if (spans.size() > max_spans) out += "; and " + std::to_string(spans.size() - max_spans) + " more";
  return out;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string JsonNumber(double v) { return std::isfinite(v) ? FormatNumber(v) : "null"; }

std::string JsonSpans(const std::vector<QualitySpan>& spans) {
  std::string out = "[";
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const auto& s = spans[i];
    out += (i ? "," : "") + std::string("{\"first\":") + std::to_string(s.first_label) +
           ",\"last\":" + std::to_string(s.last_label) + ",\"samples\":" + std::to_string(s.last - s.first + 1) +
           ",\"t_first_s\":" + JsonNumber(s.t_first_s) + ",\"t_last_s\":" + JsonNumber(s.t_last_s) + "}";
  }
  return out + "]";
}

}  // namespace

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"') out += "\\\"";
    else if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

QualityReport AssessQuality(const std::string& run, const std::vector<QualityInput>& channels) {
  QualityReport r;
  r.run = run;
  for (const auto& in : channels) {
    if (in.t_s.size() != in.value.size() || in.label.size() != in.value.size()) {
      throw std::invalid_argument("AssessQuality: channel '" + in.column + "' has t_s, value and label of other lengths");
    }
    for (std::size_t i = 1; i < in.t_s.size(); ++i) {
      if (!(in.t_s[i] > in.t_s[i - 1])) {
        throw std::invalid_argument("AssessQuality: the time of channel '" + in.column + "' does not increase strictly");
      }
    }
    ChannelQuality q;
    q.column = in.column;
    q.source = in.source;
    q.quantity = in.quantity;
    q.side = in.side;
    q.label_name = in.label_name;
    q.samples = in.value.size();
    if (q.samples == 0) {
      r.channels.push_back(q);
      continue;
    }
    std::vector<double> steps;
    for (std::size_t i = 1; i < in.t_s.size(); ++i) steps.push_back(in.t_s[i] - in.t_s[i - 1]);
    if (!steps.empty()) {
      q.median_step_s = Median(steps);
      q.rate_hz = 1 / q.median_step_s;
      double mean = 0;
      for (double s : steps) mean += s;
      mean /= static_cast<double>(steps.size());
      double var = 0;
      for (double s : steps) {
        var += (s - mean) * (s - mean);
        q.max_step_deviation_s = std::max(q.max_step_deviation_s, std::abs(s - q.median_step_s));
      }
      q.step_std_s = std::sqrt(var / static_cast<double>(steps.size()));
      for (std::size_t i = 0; i < steps.size(); ++i) {
        if (steps[i] > kGapSteps * q.median_step_s) q.gaps.push_back(Span(in, i, i + 1));
      }
    }
    q.min_value = *std::min_element(in.value.begin(), in.value.end());
    q.max_value = *std::max_element(in.value.begin(), in.value.end());
    Quantization(in.value, &q);
    q.zero_runs = Runs(in, 1, [&](std::size_t i) { return in.value[i] == 0; });
    for (const auto& s : q.zero_runs) q.zero_samples += s.last - s.first + 1;
    // Saturation: a non-zero extreme held for a while (zeros are dropouts or rest, listed above).
    // Only the extreme of the largest magnitude (both when they are symmetric): a forward-only
    // run's smallest speed held is not a limit.
    const double peak = std::max(std::abs(q.max_value), std::abs(q.min_value));
    for (const double extreme : {q.max_value, q.min_value}) {
      if (extreme == 0 || std::abs(extreme) != peak) continue;
      auto runs = Runs(in, kSaturationRun, [&](std::size_t i) { return in.value[i] == extreme; });
      if (!runs.empty() && (q.saturation_runs.empty() || std::abs(extreme) > std::abs(q.saturation_value))) {
        q.saturation_runs = std::move(runs);
        q.saturation_value = extreme;
      }
    }
    r.channels.push_back(std::move(q));
  }
  // Unsigned currents: needs the wheel of the same side.
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    ChannelQuality& q = r.channels[c];
    if (q.quantity != "current" || q.side.empty() || q.samples == 0) continue;
    QualityInput derived;
    const QualityInput* wheel = FindWheel(channels, q.side, &derived);
    if (!wheel) continue;
    q.reverse_runs = Runs(*wheel, 1, [&](std::size_t i) { return wheel->value[i] < 0; });
    for (const auto& s : q.reverse_runs) q.reverse_samples += s.last - s.first + 1;
    q.unsigned_current = q.reverse_samples > 0 && q.min_value >= 0;
  }
  return r;
}

std::string FormatQualityText(const QualityReport& report, std::size_t max_spans) {
  std::ostringstream os;
  os << "data quality of " << report.run << "\n";
  for (const auto& n : report.notes) os << "  note: " << n << "\n";
  for (const auto& q : report.channels) {
    os << "  " << q.column << " <- " << q.source << ": " << q.samples << " samples";
    if (q.samples < 2) {
      os << "\n";
      continue;
    }
    os << " at " << Num(q.rate_hz) << " Hz (step " << Num(q.median_step_s) << " s, jitter sd " << Num(q.step_std_s)
       << " s, max " << Num(q.max_step_deviation_s) << " s), range [" << Num(q.min_value) << ", " << Num(q.max_value)
       << "]\n";
    if (!q.gaps.empty()) os << "    time gaps (" << q.gaps.size() << "): " << SpanList(q.gaps, q.label_name, max_spans) << "\n";
    if (q.quantized) {
      os << "    quantized: step " << Num(q.quantization_step) << ", " << q.distinct_values << " distinct values\n";
    } else if (q.distinct_values < kMinLevels) {
      os << "    only " << q.distinct_values << " distinct values (set-points rather than measurements?)\n";
    }
    if (q.zero_samples > 0) {
      os << "    exact zeros (dropouts?): " << q.zero_samples << " samples (" << Num(100.0 * q.zero_samples / q.samples)
         << " %) in " << q.zero_runs.size() << " runs: " << SpanList(q.zero_runs, q.label_name, max_spans) << "\n";
    }
    if (q.unsigned_current) {
      os << "    unsigned current: never negative while the " << q.side << " wheel turns backwards (" << q.reverse_samples
         << " samples: " << SpanList(q.reverse_runs, q.label_name, max_spans) << ")\n";
    }
    if (!q.saturation_runs.empty()) {
      os << "    held at its extreme " << Num(q.saturation_value) << " (saturation?): "
         << SpanList(q.saturation_runs, q.label_name, max_spans) << "\n";
    }
  }
  return os.str();
}

std::string FormatQualityJson(const QualityReport& report) {
  std::string out = "{\"run\":" + JsonString(report.run) + ",\"notes\":[";
  for (std::size_t i = 0; i < report.notes.size(); ++i) out += (i ? "," : "") + JsonString(report.notes[i]);
  out += "],\"channels\":[";
  for (std::size_t c = 0; c < report.channels.size(); ++c) {
    const auto& q = report.channels[c];
    out += (c ? "," : "") + std::string("{\"column\":") + JsonString(q.column) + ",\"source\":" + JsonString(q.source) +
           ",\"quantity\":" + JsonString(q.quantity) + ",\"side\":" + JsonString(q.side) +
           ",\"label\":" + JsonString(q.label_name) + ",\"samples\":" + std::to_string(q.samples) +
           ",\"rate_hz\":" + JsonNumber(q.rate_hz) + ",\"jitter\":{\"median_step_s\":" + JsonNumber(q.median_step_s) +
           ",\"step_std_s\":" + JsonNumber(q.step_std_s) + ",\"max_step_deviation_s\":" + JsonNumber(q.max_step_deviation_s) +
           "},\"min\":" + JsonNumber(q.min_value) + ",\"max\":" + JsonNumber(q.max_value) +
           ",\"gaps\":" + JsonSpans(q.gaps) + ",\"quantization\":{\"quantized\":" + (q.quantized ? "true" : "false") +
           ",\"step\":" + JsonNumber(q.quantization_step) + ",\"distinct_values\":" + std::to_string(q.distinct_values) +
           "},\"dropouts\":{\"zero_samples\":" + std::to_string(q.zero_samples) + ",\"runs\":" + JsonSpans(q.zero_runs) +
           "},\"unsigned_current\":{\"unsigned\":" + (q.unsigned_current ? "true" : "false") +
           ",\"reverse_samples\":" + std::to_string(q.reverse_samples) + ",\"reverse_runs\":" + JsonSpans(q.reverse_runs) +
           "},\"saturation\":{\"value\":" + JsonNumber(q.saturation_value) + ",\"runs\":" + JsonSpans(q.saturation_runs) + "}}";
  }
  return out + "]}";
}

}  // namespace wmrid
