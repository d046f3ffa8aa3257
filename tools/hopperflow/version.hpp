// The program's version: the project's number and the commit it was built from (git describe,
// "-dirty" for a working tree with changes), taken at build time; every run record stores it.
#pragma once

namespace hopperflow::cli {
extern const char* const kVersion;  // e.g. "0.1.0 (5c7b850)"
}
