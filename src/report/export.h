#pragma once
// silo export DIR: a sweep's or a run's results as files other programs read directly.
//   DIR/export/profiles.csv   one tidy table: a row per configuration and outlet bin, with the
//                             paper's scalings (docs/RESULTS.md lists the columns);
//   DIR/export/field_<configuration>.vti   each time-averaged field.csv as VTK ImageData
//                             (ParaView), cell data: velocity, speed, solid_fraction, errors.
#include <string>
#include <vector>

namespace silo {

struct ExportResult {
  std::string profiles;             // the path of profiles.csv
  std::vector<std::string> fields;  // the .vti written
  int configurations = 0;
  long rows = 0;
};

ExportResult export_results(const std::string& dir);

// The header of profiles.csv, in order.
const std::vector<std::string>& profile_export_columns();

}  // namespace silo
