#pragma once
// Strict reading of a TOML table: typed getters that check ranges and name the key in every
// error, and a final check that rejects keys nobody asked for (a typo must not be ignored).
#include <toml++/toml.h>

#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bagnold {

/// Bad input: the message names the key, the value given and what is allowed.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StrictTable {
 public:
  /// `path` is the dotted name of this table in the file ("contact"), used in messages.
  StrictTable(const toml::table* table, std::string path);

  bool has(const std::string& key) const;
  StrictTable table(const std::string& key, bool required = true);

  double number(const std::string& key, std::optional<double> fallback = std::nullopt);
  /// A number in [lo, hi] (or (lo, hi] etc.: `lo_open`, `hi_open`).
  double number_in(const std::string& key, double lo, double hi, std::optional<double> fallback,
                   bool lo_open = false, bool hi_open = false);
  std::int64_t integer_in(const std::string& key, std::int64_t lo, std::int64_t hi,
                          std::optional<std::int64_t> fallback = std::nullopt);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt);
  std::vector<double> numbers(const std::string& key, std::size_t count,
                              std::optional<std::vector<double>> fallback = std::nullopt);
  std::vector<bool> booleans(const std::string& key, std::size_t count,
                             std::optional<std::vector<bool>> fallback = std::nullopt);
  /// Each element of an array of tables.
  std::vector<StrictTable> tables(const std::string& key);

  /// Throws if the table holds a key that was never read (call after reading everything).
  /// `misplaced` names real keys that this scene does not use, each with what it needs (e.g.
  /// {"friction", "needs contact.tangential = \"spring\" ..."}): a key found there is reported
  /// with that reason instead of as a misspelling.
  void reject_unknown(const std::vector<std::pair<std::string, std::string>>& misplaced = {}) const;

  std::string name(const std::string& key) const;

 private:
  const toml::node* get(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& value,
                         const std::string& allowed) const;

  const toml::table* table_;
  std::string path_;
  std::set<std::string> used_;
};

/// Describe a TOML node's value for an error message.
std::string describe(const toml::node& node);

}  // namespace bagnold
