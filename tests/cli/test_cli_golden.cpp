// Golden files: every committed table regenerates byte for byte from its database, so a change
// in how the tables map stored runs to classes and notation (sweeps/table.cpp) cannot pass
// unnoticed.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_command.hpp"

namespace fs = std::filesystem;

TEST_CASE("every committed results table regenerates byte for byte from its database", "[cli][golden]") {
  int compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(HOPPERFLOW_SOURCE_DIR) / "results")) {
    if (entry.path().extension() != ".sqlite") continue;
    fs::path md = entry.path();
    md.replace_extension(".md");
    if (!fs::exists(md)) continue;
    std::ifstream in(md);
    std::stringstream committed;
    committed << in.rdbuf();
    const CommandResult table = run_hopperflow("table --db " + entry.path().string());
    INFO(entry.path().string() << "\n" << table.err);
    REQUIRE(table.status == 0);
    CHECK(table.out == committed.str());
    ++compared;
  }
  CHECK(compared >= 9);
}
