#include "pipeline/case_command.hpp"

#include <filesystem>

#include "common/config/describe.hpp"
#include "common/config/parse.hpp"
#include "common/core/case_parameters.hpp"
#include "common/core/log.hpp"
#include "solver/solid/case/solid_case.hpp"
#include "valvesim/version.hpp"

namespace valvesim {

std::string case_file_defaults() {
  return "# valvesim " + std::string(kVersion) +
         " case file: every key with its default, type, range, unit and help.\n"
         "# Reals accept units (\"0.2 mm\", \"1.2 MPa\"); bare numbers are SI.\n" +
         config::describe(solid::solid_case_file_schema());
}

int run_case(const std::string& file, const std::map<std::string, std::string>& parameters,
             const std::string& output_folder) {
  const std::string text = read_case_text(file, parameters);
  const config::Node root = config::parse_string(text, solid::solid_case_file_schema(), file);
  if (!root.string("title").empty()) log::info("case: {}", root.string("title"));
  solid::SolidRunOptions options;
  options.output_folder = output_folder;
  solid::SolidCase c(root.section("solid"), std::filesystem::absolute(file), options);
  c.run();
  log::info("results in {}", c.output_folder().string());
  return 0;
}

}  // namespace valvesim
