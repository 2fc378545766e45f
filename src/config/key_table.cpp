#include "pneushield/config/key_table.hpp"

namespace pneushield {
namespace {

std::string Interval(double lo, double hi, bool lo_open, bool hi_open) {
  return std::string(lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) + (hi_open ? ")" : "]");
}

// A table cell: a '|' would end the cell, a line break the row.
std::string Cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

}  // namespace

KeyRule AnyValue() { return {{}, "any number"}; }

KeyRule Positive(std::string text) {
  return {[](double x) { return x > 0.0; }, std::move(text)};
}

KeyRule AtLeast(double lo, std::string text) {
  if (text.empty()) text = "must be >= " + FormatNumber(lo);
  return {[lo](double x) { return x >= lo; }, std::move(text)};
}

KeyRule Within(double lo, double hi, bool lo_open, bool hi_open, std::string text) {
  if (text.empty()) text = "must lie in " + Interval(lo, hi, lo_open, hi_open);
  return {[=](double x) { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }, std::move(text)};
}

KeyRule Satisfies(std::function<bool(double)> ok, std::string text) { return {std::move(ok), std::move(text)}; }

std::string KeyDefaultText(double value) { return FormatNumber(value); }

std::string KeyDefaultText(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + FormatNumber(values[i]);
  return text + "]";
}

std::string KeyDefaultText(const std::string& value) { return value.empty() ? "\"\"" : "`" + value + "`"; }

std::string KeyTableMarkdown(const KeySectionDoc& section) {
  std::string text = "| key | unit | default | allowed | meaning |\n|---|---|---|---|---|\n";
  for (const KeyDoc& k : section.keys)
    text += "| `" + k.name + "` | " + Cell(k.unit) + " | " + Cell(k.default_value) + " | " + Cell(k.rule) + " | " +
            Cell(k.description) + " |\n";
  return text;
}

}  // namespace pneushield
