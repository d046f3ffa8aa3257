// Reading a sweep database from a test: one value of a query, as text.
#pragma once

#include <sqlite3.h>

#include <catch2/catch.hpp>
#include <string>

#include "sweeps/store.hpp"

// The first column of the first row of `sql` on the database `db` (opened read-only), "" if NULL.
inline std::string db_scalar(const std::string& db, const std::string& sql) {
  const hopperflow::sweeps::Store store(db, true);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(store.handle(), sql.c_str(), -1, &st, nullptr) == SQLITE_OK);
  REQUIRE(sqlite3_step(st) == SQLITE_ROW);
  const unsigned char* t = sqlite3_column_text(st, 0);
  std::string v = t ? reinterpret_cast<const char*>(t) : "";
  sqlite3_finalize(st);
  return v;
}
