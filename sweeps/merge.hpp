// Merging shard databases (or any databases of the same sweep) into one: every run and settled
// cell copied in one transaction, conflicts refused before anything is written, idempotent.
#pragma once

#include <string>
#include <vector>

namespace hopperflow::sweeps {

struct MergeSummary {
  int sources = 0;
  int runs_added = 0;     // copied now
  int runs_present = 0;   // already in the target (or in an earlier source), identical
  int cells_settled = 0;  // marked done now
  int cells_done = 0;     // done in the target after the merge
  int cells_total = 0;
  bool created = false;  // the target was made by this merge
};

// Merges `sources` into `into` (created if missing, with every cell of the sweep), which is left
// in rollback-journal mode: one self-contained file, safe on shared filesystems. Throws
// InputError, with nothing written, if a source is missing or not a sweep database, if the
// sources or the target belong to different sweeps, if the target is itself a shard, or if two
// databases hold different results for the same (cell, f) or the same settled cell.
MergeSummary merge_databases(const std::string& into, const std::vector<std::string>& sources);

}  // namespace hopperflow::sweeps
