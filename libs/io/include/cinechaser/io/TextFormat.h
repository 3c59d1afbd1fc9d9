#pragma once
// Private helpers for the text formats (CSV fields, numbers) shared by readers and writers.
#include <optional>
#include <string>
#include <vector>

namespace cinechaser::textformat {

/// Splits one CSV line into fields (RFC 4180 quoting: "a,b" and "" inside quotes).
/// Returns std::nullopt when a quoted field is not closed.
std::optional<std::vector<std::string>> splitCsvLine(const std::string& line);

/// Quotes a CSV field when it contains a comma, a quote or a line break.
std::string csvField(const std::string& s);

/// Strips spaces, tabs and a trailing '\r'.
std::string trim(const std::string& s);

/// Shortest text that reads back to exactly `v` ("nan", "inf", "-inf" for non-finite values).
std::string formatDouble(double v);

/// Fixed-point text with `decimals` digits ("nan"/"inf" for non-finite values).
std::string formatFixed(double v, int decimals);

}  // namespace cinechaser::textformat
