// Table 1 of Langston, Matchett et al. (2009): critical outlets of a 45 degree wedge with
// phi = 28 deg, phi_w = 17 deg, T = 2500 Pa, unvibrated and with four vibrated sections.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "arc/stress_arc.hpp"

namespace hopperflow::arc {

struct Table1Case {
  std::string name;                         // active, passive, vib1 ... vib4
  std::optional<VibratedSection> vibrated;  // in units of H (x/H); whole hopper for "active"
  double paper_x = 0.0;                     // x_crit / H as printed in Table 1
  double paper_outlet = 0.0;                // outlet / H as printed in Table 1
};

// The six rows of Table 1, as printed.
std::vector<Table1Case> table1_cases();

// The hopper of Table 1 with H = 1 m and bulk density set from the group rho g H / T.
Hopper table1_hopper(double rho_g_H_over_T, const std::optional<VibratedSection>& vibrated);

struct Table1Row {
  Table1Case paper;
  double x = 0.0;       // computed x_crit / H
  double outlet = 0.0;  // computed outlet / H = 2 x tan(alpha)
};

struct Table1Result {
  double rho_g_H_over_T = 0.0;  // the one free group, fitted to the passive row
  std::vector<Table1Row> rows;
};

// Fits rho g H / T so that the passive critical arch is at x/H = 0.193, then evaluates every row.
Table1Result reproduce_table1();

}  // namespace hopperflow::arc
