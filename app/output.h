#pragma once
// The run-output library (rubblequake/output/output.h) under the app's names, and the column
// tables the subcommands write their CSV files from (rubblequake/output/csv_columns.h; issue 18:
// no column addressed by number).
#include "rubblequake/output/csv_columns.h"
#include "rubblequake/output/output.h"

namespace rubblequake::app {
using output::csv_column;
using output::csv_header;
using output::CsvColumn;
using output::run_gnuplot;
using output::RunDirectory;
using output::write_csv;
using output::write_csv_row;
using output::write_file_atomically;
}  // namespace rubblequake::app
