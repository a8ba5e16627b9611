// The validation report's rows, shared by its parts (validate.cpp, daylight_rows.cpp).
#pragma once

#include <string>

namespace lwvalidate {

// A row: lightwell's value against a reference, within a tolerance that is relative
// (value / reference − 1), or absolute where `relative` is false.
void add(const std::string &group, const std::string &name, const std::string &quantity, const std::string &unit,
         double reference, double value, double tolerance, bool relative = true);

// A check that is not a number against a reference: listed in the report; false fails it.
void require(bool holds, const std::string &what);

// The daylight rows: the sky components of CIE 171 TC 5.9–5.13, the Perez sky against
// Radiance, and a year under an open sky.
void daylight_cases();

}  // namespace lwvalidate
