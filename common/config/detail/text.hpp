#pragma once
// Text helpers shared by the configuration sources: suggestions by edit distance,
// number formatting and scanning, lists in messages. Internal to valvesim_config.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace valvesim::config::detail {

/// Optimal-string-alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidates closest to `word`: an exact match ignoring case wins, otherwise those
/// within a distance that scales with the word length. Empty when nothing is close.
std::vector<std::string> nearest(const std::string& word,
                                 const std::vector<std::string>& candidates);

/// "did you mean 'x'? " / "did you mean 'x' or 'y'? " / "" for nearest()'s result.
std::string did_you_mean(const std::vector<std::string>& suggestions);

/// Joins with ", ".
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

/// Shortest text that reads back as exactly `value` ("0.0005", "1e6", "-2.5e-9").
std::string format_real(double value);

std::string to_lower(std::string_view text);
std::string_view trim(std::string_view text);

/// Length of the decimal number at the start of `text` ([+-] digits [. digits] [e[+-]digits]),
/// 0 when there is none.
std::size_t scan_number(std::string_view text);

/// True for spellings of NaN and infinity ("nan", ".inf", "-Infinity", ...).
bool names_non_finite(std::string_view text);

/// "a"/"an" followed by `noun`.
std::string with_article(const std::string& noun);

}  // namespace valvesim::config::detail
