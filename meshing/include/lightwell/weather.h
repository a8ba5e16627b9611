// Climate data for annual daylight: EnergyPlus weather files (EPW) and the Perez all-weather
// sky of each hour (docs/daylight.md, "Annual daylight").
//
// Units: irradiance in W/m², illuminance in lx, temperature in °C, angles in degrees.
#pragma once

#include "lightwell/sky.h"

#include <string>
#include <vector>

namespace lw {

// One hour of a weather file. The radiation is the hour's mean, the hour the one ending at
// `hour` local standard time (EPW's convention: hour 1 is 00:00–01:00).
struct WeatherHour {
  int month = 1, day = 1, hour = 1;  // 1…12, 1…31, 1…24
  double dry_bulb_c = 0, dew_point_c = 11;
  double global_horizontal_w_m2 = 0, direct_normal_w_m2 = 0, diffuse_horizontal_w_m2 = 0;
};

struct Weather {
  std::string file;  // where it came from
  std::string city, region, country, source;
  double latitude_deg = 0, longitude_deg = 0;  // north, east positive
  double utc_offset_h = 0;                     // of local standard time, east positive
  double elevation_m = 0;
  int year = 2019;  // the calendar the sun's position is computed for (a typical year's files mix years)
  std::vector<WeatherHour> hours;  // 8760 (or 8784 for a leap year), in file order
};

// Reads an EnergyPlus weather file: the LOCATION line and the hourly records (eight header
// lines, then one record of 35 fields per hour). Missing radiation (EPW's 9999) and missing
// dew points (99.9) are allowed and read as 0 W/m² and 11 °C. Throws InputError naming the
// file, the line and the field for anything malformed: a latitude outside ±90°, a wrong
// field count, a month 13, negative radiation, fewer than a year's hours.
Weather read_epw(const std::string &path);

// The Perez all-weather sky (Perez, Seals and Michalsky 1993) of one hour.
struct PerezSkyConditions {
  double epsilon = 1;  // sky clearness ε (Perez et al. 1990, eq. 1), 1 (overcast) … 12
  double delta = 0;    // sky brightness Δ (eq. 2)
  int category = 0;    // ε's bin, 0…7
  double diffuse_horizontal_lx = 0, direct_normal_lx = 0;  // from Perez et al. 1990's luminous efficacies
};

// ε, Δ and the illuminances of an hour whose sun stands at `sun_zenith_deg`, from its diffuse
// horizontal and direct normal irradiance (W/m²), the day of the year (the sun's distance)
// and the dew point (the atmosphere's precipitable water, W = exp(0.07 T_d − 0.075) cm).
PerezSkyConditions perez_conditions(double diffuse_horizontal_w_m2, double direct_normal_w_m2,
                                    double sun_zenith_deg, int day_of_year, double dew_point_c);

// The sky of one hour of `w`: a Model::Perez sky with the hour's sun (at the hour's middle),
// scaled by the illuminances of perez_conditions. `ground_reflectance` and `north_deg` as in Sky.
Sky weather_sky(const Weather &w, const WeatherHour &h, double ground_reflectance = 0.2, double north_deg = 0);

// Day of the year (1…366) of a month and day in `year`.
int day_of_year(int year, int month, int day);

}  // namespace lw
