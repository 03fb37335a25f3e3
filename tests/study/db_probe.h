#pragma once
// Reads the study database from tests with plain SQL (independent of the library's own code).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>
#include <vector>

namespace pdm::study::test {

/// Rows of a query, each row's columns joined by '|' (NULL as "NULL").
inline std::vector<std::string> query(const std::filesystem::path& db, const std::string& sql) {
  sqlite3* h = nullptr;
  std::vector<std::string> rows;
  if (sqlite3_open_v2(db.string().c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot open " << db;
    sqlite3_close(h);
    return rows;
  }
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << sqlite3_errmsg(h) << " in " << sql;
  } else {
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        if (c) row += '|';
        const auto* t = sqlite3_column_text(st, c);
        row += t ? reinterpret_cast<const char*>(t) : "NULL";
      }
      rows.push_back(row);
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return rows;
}

inline std::string scalar(const std::filesystem::path& db, const std::string& sql) {
  auto rows = query(db, sql);
  return rows.empty() ? "" : rows.front();
}

/// Every row of every table, for "nothing changed" comparisons.
inline std::vector<std::string> dump(const std::filesystem::path& db) {
  std::vector<std::string> out;
  for (const auto& table :
       query(db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")) {
    out.push_back("## " + table);
    for (auto& r : query(db, "SELECT * FROM " + table + " ORDER BY 1, 2"))
      out.push_back(r);
  }
  return out;
}

}  // namespace pdm::study::test
