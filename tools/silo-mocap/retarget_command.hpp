// The retargeting subcommands of silo-mocap (retarget_command.cpp), and the help text
// they share with the others (main.cpp).
#pragma once

/// silo-mocap's help (every command's; -h or --help anywhere prints it).
void print_help();
/// silo-mocap retarget FILE [--asf SKEL.asf] -o OUT.csv
int run_retarget(int argc, char** argv);
/// silo-mocap retarget-report MOCAP... [--glitch TRIAL[:FIRST-LAST]]... -o REPORT.md [--clamps-csv CLAMPS.csv]
int run_retarget_report(int argc, char** argv);
