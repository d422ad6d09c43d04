#pragma once
// Compute, then render from one field list: a command builds its result as Fields (name, unit, value)
// once, and the same list is written as the table, the CSV and the JSON.
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace wncs::cli::render {

/// One result value. `json` is its JSON value (number, bool, string, null or an object of details),
/// `text` the same for a table/CSV cell; `show` says where it appears (some details are JSON-only,
/// some human summaries table-only).
struct Field {
  enum class Show { all, json_only, text_only };
  Field() = default;
  Field(std::string name_, std::string unit_, nlohmann::ordered_json json_, std::string text_, Show show_ = Show::all,
        std::string label_ = {})
      : name(std::move(name_)),
        unit(std::move(unit_)),
        json(std::move(json_)),
        text(std::move(text_)),
        show(show_),
        label(std::move(label_)) {}
  std::string name;
  std::string unit;  ///< "s", "%", "" (dimensionless or plant units); documentation of the value
  nlohmann::ordered_json json;
  std::string text;
  Show show = Show::all;
  std::string label;  ///< the table's row label when it is not the name (a human phrase); CSV and JSON use name
};
using Fields = std::vector<Field>;

/// A number: JSON number, text num(v).
Field number(std::string name, std::string unit, double v);
/// A number shown with `sig` significant digits; a missing value (nullopt or not finite) is JSON null
/// and an empty text (an empty CSV cell: the CSV convention of docs/cli-conventions, tests/csv).
Field number(std::string name, std::string unit, std::optional<double> v, int sig);
/// A verdict: JSON bool, text "yes"/"no".
Field verdict(std::string name, bool v);
/// A label: JSON string, the same text.
Field text(std::string name, std::string v);
/// A field in the JSON only (a structured detail: coefficients, poles, a reason).
Field json_only(std::string name, nlohmann::ordered_json v);
/// A field in the table and CSV only (text), e.g. a column whose JSON key differs.
Field text_only(std::string name, std::string v);

/// The text fields as rows {name, text}.
std::vector<std::vector<std::string>> text_rows(const Fields& f);
/// Two-column table (headers {key, value}) of the text fields, each row labelled by its label (else name).
void print_table(std::ostream& os, const Fields& f, const std::string& key = "metric",
                 const std::string& value = "value");
/// CSV key,value of the text fields.
void print_csv(std::ostream& os, const Fields& f, const std::string& key = "metric",
               const std::string& value = "value");
/// Records (one field list per row, the same names in each): a CSV with the field names as header and
/// the text of each record as a row.
void print_csv(std::ostream& os, const std::vector<Fields>& records);
/// The JSON fields appended to `head`, in order.
nlohmann::ordered_json to_json(const Fields& f, nlohmann::ordered_json head = nlohmann::ordered_json::object());

}  // namespace wncs::cli::render
