#include "render/fields.hpp"

#include "render/table.hpp"

namespace wncs::cli::render {

Field number(std::string name, std::string unit, double v) {
  return {std::move(name), std::move(unit), v, num(v), Field::Show::all};
}

Field verdict(std::string name, bool v) { return {std::move(name), "", v, v ? "yes" : "no", Field::Show::all}; }

std::vector<std::vector<std::string>> text_rows(const Fields& f) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& x : f)
    if (x.show != Field::Show::json_only) rows.push_back({x.name, x.text});
  return rows;
}

void print_table(std::ostream& os, const Fields& f, const std::string& key, const std::string& value) {
  Table t({key, value});
  for (auto& r : text_rows(f)) t.add(r);
  t.print(os);
}

void print_csv(std::ostream& os, const Fields& f, const std::string& key, const std::string& value) {
  render::print_csv(os, {key, value}, text_rows(f));
}

nlohmann::ordered_json to_json(const Fields& f, nlohmann::ordered_json head) {
  for (const auto& x : f)
    if (x.show != Field::Show::text_only) head[x.name] = x.json;
  return head;
}

}  // namespace wncs::cli::render
