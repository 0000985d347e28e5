#pragma once
// Numbers that may be NaN (a reading not taken, a bound not found), in
// SQLite and in JSON, neither of which has a NaN: both keep it as NULL /
// null, which reads back as NaN. Private to db/.

#include <SQLiteCpp/Column.h>
#include <SQLiteCpp/Statement.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

namespace pickcell::db {

inline void bind_real(SQLite::Statement& s, int index, double value) {
  if (std::isfinite(value)) {
    s.bind(index, value);
  } else {
    s.bind(index);
  }
}

inline double real_or_nan(const SQLite::Column& c) {
  return c.isNull() ? std::numeric_limits<double>::quiet_NaN() : c.getDouble();
}

inline nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

inline double number_of(const nlohmann::json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace pickcell::db
