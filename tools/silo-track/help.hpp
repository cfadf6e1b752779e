// silo-track's --help text.
#pragma once

namespace silo::cli {

/// Print silo-track's help to stdout.
void print_track_help();

} // namespace silo::cli
