#include "render/fields.hpp"

#include <cmath>

#include "render/table.hpp"

namespace wncs::cli::render {

Field number(std::string name, std::string unit, double v) {
  return {std::move(name), std::move(unit), v, num(v), Field::Show::all};
}

Field number(std::string name, std::string unit, std::optional<double> v, int sig) {
  if (!v || !std::isfinite(*v)) return {std::move(name), std::move(unit), nullptr, "", Field::Show::all};
  return {std::move(name), std::move(unit), *v, num(*v, sig), Field::Show::all};
}

Field verdict(std::string name, bool v) { return {std::move(name), "", v, v ? "yes" : "no", Field::Show::all}; }

Field text(std::string name, std::string v) {
  Field f{std::move(name), "", v, v, Field::Show::all};
  return f;
}

Field json_only(std::string name, nlohmann::ordered_json v) {
  return {std::move(name), "", std::move(v), "", Field::Show::json_only};
}

Field text_only(std::string name, std::string v) {
  return {std::move(name), "", nullptr, std::move(v), Field::Show::text_only};
}

std::vector<std::vector<std::string>> text_rows(const Fields& f) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& x : f)
    if (x.show != Field::Show::json_only) rows.push_back({x.name, x.text});
  return rows;
}

void print_table(std::ostream& os, const Fields& f, const std::string& key, const std::string& value) {
  Table t({key, value});
  for (const auto& x : f)
    if (x.show != Field::Show::json_only) t.add({x.label.empty() ? x.name : x.label, x.text});
  t.print(os);
}

void print_csv(std::ostream& os, const Fields& f, const std::string& key, const std::string& value) {
  render::print_csv(os, {key, value}, text_rows(f));
}

void print_csv(std::ostream& os, const std::vector<Fields>& records) {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
  for (const auto& rec : records) {
    std::vector<std::string> row;
    for (const auto& x : rec)
      if (x.show != Field::Show::json_only) {
        if (rows.empty()) head.push_back(x.name);
        row.push_back(x.text);
      }
    rows.push_back(std::move(row));
  }
  render::print_csv(os, head, rows);
}

nlohmann::ordered_json to_json(const Fields& f, nlohmann::ordered_json head) {
  for (const auto& x : f)
    if (x.show != Field::Show::text_only) head[x.name] = x.json;
  return head;
}

}  // namespace wncs::cli::render
