// tools/common/cli_options.hpp - how the silo tools read their command line, on CLI11.
//
// The conventions every tool keeps (and tests/tools pin):
//   * -h or --help anywhere prints the tool's own hand-written help and exits 0 (CLI11's
//     generated help is not used);
//   * a usage error is usage_error(tool, message): "tool: message\nTry 'tool --help'.", exit 2;
//   * options are read in the order given: each option's callback runs as it is parsed, so
//     the last of a repeated option counts, "--x --no-x" ends with --no-x, and the first bad
//     value on the line is the one reported (unknown options only after all values);
//   * an option takes the next argument as its value whatever it looks like ("--azimuth -30");
//     CLI11 also reads "--name=value" and "-ovalue";
//   * an option whose value is missing (it ends the line) says "option NAME needs a value",
//     or its own message: the helpers below keep that as the option's description, which is
//     free since the help text is written by hand;
//   * arguments that are not options (INPUT, "-" for stdin) come back in order, mixed freely
//     with the options; anything else starting with '-' is "unknown option 'X'".
// CLI11 throws; that is fine here (the no-exceptions rule is the header-only core's, include/silo).
//
// A tool (silo-pack's, shortened; silo-segment adds add_segmentation_options()):
//   silo::cli::tool_app app;
//   silo::cli::add_string(app, "-o,--output", out, "-o needs LIB.silo");
//   silo::cli::add_number(app, "--azimuths", o.azimuth_count, 1, 3600, "--azimuths needs 1..3600");
//   silo::cli::add_flag(app, "-q,--quiet", quiet);
//   std::vector<std::string> inputs;
//   if (auto rc = silo::cli::parse(app, tool, argc, argv, print_help, &inputs)) return *rc;
#pragma once

#include "common/cli.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace silo::cli {

/// A bad option value: thrown by the callbacks given to the helpers below; parse() prints the
/// message with usage_error().
struct usage_failure : CLI::ParseError {
    explicit usage_failure(std::string message)
        : CLI::ParseError("usage_failure", std::move(message), CLI::ExitCodes::ValidationError) {}
};

/// A CLI::App for a silo tool: no CLI11 help flag (parse() prints the tool's own help),
/// arguments that are no option kept for parse(), the last of a repeated option counting.
class tool_app : public CLI::App {
public:
    tool_app() {
        set_help_flag();
        allow_extras();
        option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
};

/// An option with one value, handed to `set` as given when it is parsed; `set` throws
/// usage_failure for a bad value.  A missing value is the usage error `missing` (e.g.
/// "-l needs LIB.silo"), or "option NAME needs a value" if that is empty.
inline CLI::Option* add_value(CLI::App& app, const std::string& names, std::function<void(const std::string&)> set,
                              std::string missing = {}) {
    return app.add_option_function<std::string>(names, std::move(set), std::move(missing))->trigger_on_parse();
}

/// An option whose value is kept as given in `out`.
inline CLI::Option* add_string(CLI::App& app, const std::string& names, std::string& out, std::string missing = {}) {
    return add_value(app, names, [&out](const std::string& v) { out = v; }, std::move(missing));
}

/// The tools' number syntax: all of `s` read by strtod ("1e3", "-2.5", " 7"; not "7x" or ""), finite.
inline bool parse_number(const std::string& s, double& out) {
    if (s.empty()) return false;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && std::isfinite(out);
}

/// A number option: parse_number(), lo <= x <= hi, and a whole number if `whole`; a bad or
/// missing value is the usage error `message` (e.g. "--hits needs 1..64").  `set` gets x.
inline CLI::Option* add_number(CLI::App& app, const std::string& names, double lo, double hi, const std::string& message,
                               std::function<void(double)> set, bool whole = false) {
    return add_value(
        app, names,
        [=, set = std::move(set)](const std::string& v) {
            double x = 0;
            if (!parse_number(v, x) || x < lo || x > hi || (whole && x != std::floor(x))) throw usage_failure(message);
            set(x);
        },
        message);
}

/// The same into `out`; an integer type takes whole numbers only.
template <class T>
CLI::Option* add_number(CLI::App& app, const std::string& names, T& out, double lo, double hi, const std::string& message) {
    return add_number(app, names, lo, hi, message, [&out](double x) { out = static_cast<T>(x); }, std::is_integral_v<T>);
}

/// A flag: `set` runs each time it is given, in turn with the other options.
inline CLI::Option* add_flag(CLI::App& app, const std::string& names, std::function<void()> set) {
    return app.add_flag_callback(names, std::move(set))->trigger_on_parse();
}

/// A flag that sets `out` to `value`.
inline CLI::Option* add_flag(CLI::App& app, const std::string& names, bool& out, bool value = true) {
    return add_flag(app, names, [&out, value] { out = value; });
}

/// Read argv[1] .. argv[argc - 1] into the options of `app` (a tool_app).  -h or --help anywhere:
/// help(), exit code 0.  The arguments that are not options go to `operands` in order; one that
/// starts with '-' (other than "-" itself) is the usage error "<unknown> 'X'", and so is every
/// one when `operands` is null.  Usage errors are printed with usage_error(tool, ...).
/// @return nothing to go on, or the exit code to end with
inline std::optional<int> parse(CLI::App& app, std::string_view tool, int argc, const char* const* argv, void (*help)(),
                                std::vector<std::string>* operands = nullptr, std::string_view unknown = "unknown option") {
    for (int i = 1; i < argc; ++i)
        if (std::string_view(argv[i]) == "-h" || std::string_view(argv[i]) == "--help") {
            help();
            return 0;
        }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ArgumentMismatch& e) {
        // Every option takes exactly one value, whatever it looks like, so only the last
        // argument can lack one: "-o", "-qo" (-q, then -o) or "--output=".
        std::string name = argv[argc - 1];
        if (name.size() > 2 && name[0] == '-' && name[1] != '-') name = std::string("-") + name.back();
        if (name.rfind("--", 0) == 0) name = name.substr(0, name.find('='));
        const CLI::Option* o = app.get_option_no_throw(name);
        if (!o) return usage_error(tool, e.what());
        return usage_error(tool, o->get_description().empty() ? "option " + name + " needs a value" : o->get_description());
    } catch (const CLI::ParseError& e) {
        return usage_error(tool, e.what());
    }
    for (const std::string& a : app.remaining()) {
        const bool option_like = a.size() > 1 && a[0] == '-';
        if (option_like || !operands) return usage_error(tool, std::string(unknown) + " '" + a + "'");
        operands->push_back(a);
    }
    return std::nullopt;
}

} // namespace silo::cli
