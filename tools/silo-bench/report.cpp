// silo-bench's output: the stages' reports as text or as one JSON object.
#include "bench.hpp"

#include "common/cli.hpp"

#include "silo/library/scan_kernels.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <unistd.h>

namespace silo::bench {

namespace {

std::string human(double v, const std::string& unit) {
    char b[64];
    const double a = std::fabs(v);
    if (unit == "B" || unit == "B/s") {
        const char* u[] = {"B", "KB", "MB", "GB", "TB"};
        int k = 0;
        double x = v;
        while (std::fabs(x) >= 1000 && k < 4) {
            x /= 1000;
            ++k;
        }
        std::snprintf(b, sizeof b, "%.3g %s%s", x, u[k], unit == "B/s" ? "/s" : "");
    } else if (unit.empty()) {
        std::snprintf(b, sizeof b, "%.3f", v);
    } else if (a >= 1e6) {
        std::snprintf(b, sizeof b, "%.4g M %s", v / 1e6, unit.c_str());
    } else {
        std::snprintf(b, sizeof b, "%.4g %s", v, unit.c_str());
    }
    return b;
}

std::string cpu_model() {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) {
            const std::size_t c = line.find(':');
            return c == std::string::npos ? line : line.substr(c + 2);
        }
    return "unknown";
}

} // namespace

void print_text(const context& c, const run_output& o) {
    std::printf("silo-bench: %s, %ld logical CPUs, CPU has %s, scan kernels: turning %s, chamfer %s%s\n", cpu_model().c_str(),
                ::sysconf(_SC_NPROCESSORS_ONLN), silo::to_string(silo::scan_isa_active()), silo::turning_sad_variant(),
                silo::border_chamfer_variant(), c.opt.quick ? ", --quick" : "");
    std::printf("load average (1 min) at start: %.2f; times are CPU time of one thread, best of several runs\n", o.load);
    if (!c.library.empty())
        std::printf("library: %s, %u views (%u poses x %u), %zu bytes\n", c.opt.library.c_str(), c.library.header().view_count,
                    c.library.header().pose_count, c.library.views_per_pose(), c.library_file.size());
    for (const auto& [def, r] : o.stages) {
        std::printf("\n%-10s %s [%s]\n", def->name, def->what, r.status.c_str());
        for (const metric& m : r.metrics) std::printf("  %-34s %s\n", m.key.c_str(), human(m.value, m.unit).c_str());
        if (!r.rows.empty()) {
            const bool scan_units = !r.columns.empty() && r.columns[0] == "views"; // the scan stage's table
            std::printf("  %s\n ", r.table_title.c_str());
            for (const auto& col : r.columns) std::printf(" %26s", col.c_str());
            std::printf("\n");
            for (const auto& row : r.rows) {
                std::printf(" ");
                for (std::size_t i = 0; i < row.size(); ++i)
                    std::printf(" %26s", human(row[i], !scan_units ? "" : i == 0 ? "views" : i == 1 ? "views/s" : i == 2 ? "B/s" : "").c_str());
                std::printf("\n");
            }
        }
        if (!r.note.empty()) std::printf("  (%s)\n", r.note.c_str());
    }
    std::printf("\npeak memory (ru_maxrss): %s\n", human(o.peak_rss, "B").c_str());
}

void print_json(const context& c, const run_output& o) {
    using silo::cli::append_double;
    using silo::cli::append_json_string;
    std::string s = "{\"tool\": \"silo-bench\", \"quick\": ";
    s += c.opt.quick ? "true" : "false";
    s += ", \"machine\": {\"cpu\": ";
    append_json_string(s, cpu_model());
    s += ", \"logical_cpus\": " + std::to_string(::sysconf(_SC_NPROCESSORS_ONLN));
    s += ", \"last_level_cache_bytes\": " + std::to_string(last_level_cache_bytes());
    s += ", \"scan_isa\": ";
    append_json_string(s, silo::to_string(silo::scan_isa_active()));
    s += ", \"turning_kernel\": ";
    append_json_string(s, silo::turning_sad_variant());
    s += ", \"chamfer_kernel\": ";
    append_json_string(s, silo::border_chamfer_variant());
    s += ", \"load_average_1min\": ";
    append_double(s, o.load, 4);
    s += "}, \"library\": ";
    if (c.library.empty()) {
        s += "null";
    } else {
        s += "{\"path\": ";
        append_json_string(s, c.opt.library);
        s += ", \"views\": " + std::to_string(c.library.header().view_count) + ", \"poses\": " +
             std::to_string(c.library.header().pose_count) + ", \"file_bytes\": " + std::to_string(c.library_file.size()) + "}";
    }
    s += ", \"stages\": [";
    bool first = true;
    for (const auto& [def, r] : o.stages) {
        s += first ? "\n  {\"name\": " : ",\n  {\"name\": ";
        first = false;
        append_json_string(s, def->name);
        s += ", \"what\": ";
        append_json_string(s, def->what);
        s += ", \"status\": ";
        append_json_string(s, r.status);
        s += ", \"note\": ";
        append_json_string(s, r.note);
        s += ", \"metrics\": {";
        for (std::size_t i = 0; i < r.metrics.size(); ++i) {
            if (i) s += ", ";
            append_json_string(s, r.metrics[i].key);
            s += ": ";
            append_double(s, r.metrics[i].value, 6);
        }
        s += "}, \"units\": {";
        for (std::size_t i = 0; i < r.metrics.size(); ++i) {
            if (i) s += ", ";
            append_json_string(s, r.metrics[i].key);
            s += ": ";
            append_json_string(s, r.metrics[i].unit);
        }
        s += "}";
        if (!r.rows.empty()) {
            s += ", \"table\": {\"title\": ";
            append_json_string(s, r.table_title);
            s += ", \"columns\": [";
            for (std::size_t i = 0; i < r.columns.size(); ++i) {
                if (i) s += ", ";
                append_json_string(s, r.columns[i]);
            }
            s += "], \"rows\": [";
            for (std::size_t i = 0; i < r.rows.size(); ++i) {
                s += i ? ", [" : "[";
                for (std::size_t j = 0; j < r.rows[i].size(); ++j) {
                    if (j) s += ", ";
                    append_double(s, r.rows[i][j], 6);
                }
                s += "]";
            }
            s += "]}";
        }
        s += "}";
    }
    s += "\n], \"peak_rss_bytes\": ";
    append_double(s, o.peak_rss, 12);
    s += "}\n";
    std::fputs(s.c_str(), stdout);
}

} // namespace silo::bench
