// The summary of a reproduction (results/REPRODUCTION.md, "Summary"): each claim of the paper
// beside what the databases give, and the verdict of a rule stated beside it, every number read
// from the databases. The claims are a JSON file (results/summary.json):
//
//   {"claims": [{"claim": "...", "paper": "...", "rule": "outcome", "db": "results/X.sqlite",
//                "cells": [{"params": {"B": 18}, "expect": "total", "label": "18 D"}, ...]}]}
//
// Rules:
//   outcome      each cell's P(total) against the paper's outcome: "total" (it flows), "arch"
//                (it does not flow totally) or "partial" (some discharges, not all). Yes where
//                every cell's 90 % interval lies on the paper's side of 0.5 (partial: the mean
//                discharged fraction within 0.1-0.9), no where one lies on the other side, else
//                cannot say.
//   protocol     a bisection sweep over seeds (Tables::protocol): yes where every paper value
//                lies in the central 90 % of our packings' bisections, no where none does, else
//                partly.
//   fcrit_range  a statistical sweep: the medians of f_crit where its class is finite, against
//                the paper's range "range": [lo, hi]; yes where all lie in it, no where none
//                does, else partly.
//   same_fcrit   statistical sweeps of the same cells under other settings ("dbs": [{"db",
//                "label"}]): f_crit per cell and database; yes where every pair of databases'
//                90 % intervals of a cell overlap, no where a pair is disjoint.
#pragma once

#include <string>
#include <vector>

namespace hopperflow::sweeps {

struct SummaryRow {
  std::string claim, paper, ours, verdict, rule;
};

// Reads the claims and every database they name (paths relative to `root`). Throws InputError
// naming the claim and the field for a malformed claim or a database that cannot answer it.
std::vector<SummaryRow> summarise(const std::string& claims_path, const std::string& root);

// The rows as a Markdown table (claim | paper says | we get | agree? (rule)).
std::string summary_markdown(const std::vector<SummaryRow>& rows);

// `text` with the part between the lines "<!-- summary:begin -->" and "<!-- summary:end -->"
// replaced by `table`; throws InputError if the markers are missing.
std::string splice_summary(const std::string& text, const std::string& table);

}  // namespace hopperflow::sweeps
