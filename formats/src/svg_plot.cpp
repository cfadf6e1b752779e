// Line plots as SVG text (see svg_plot.hpp).
#include "silo/io/svg_plot.hpp"

#include "atomic_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace silo::io {

namespace {

std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
        case '<': o += "&lt;"; break;
        case '>': o += "&gt;"; break;
        case '&': o += "&amp;"; break;
        case '"': o += "&quot;"; break;
        case '\'': o += "&apos;"; break;
        default:
            if (static_cast<unsigned char>(c) >= 0x20 || c == '\t') o += c; // XML 1.0 forbids other controls
        }
    }
    return o;
}

std::string num(double v, int digits = 6) {
    char buf[64];
    if (v == 0) v = 0;
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

// Tick label: as few digits as the step needs.
std::string tick_label(double v, double step) {
    if (std::abs(v) < step * 1e-9) v = 0;
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    char buf[64];
    if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4)) std::snprintf(buf, sizeof buf, "%.3g", v);
    else std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

constexpr const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

} // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
    if (hi < lo) std::swap(lo, hi);
    if (hi == lo) {
        const double pad = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
        lo -= pad;
        hi += pad;
    }
    target = std::max(1, target);
    const double raw = (hi - lo) / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw * (1 - 1e-12)) {
            step = m * mag;
            break;
        }
    const double first = std::floor(lo / step + 1e-9) * step;
    std::vector<double> t;
    for (int i = 0;; ++i) {
        const double v = first + i * step;
        t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
        if (v >= hi - step * 1e-9 || i > 1000) break;
    }
    if (t.size() < 2) t.push_back(first + step);
    return t;
}

bool plot_svg(std::span<const plot_series> series, std::string& svg, std::string& error, const plot_options& o) {
    if (series.empty()) {
        error = "a plot needs at least one series";
        return false;
    }
    if (o.width < 200 || o.height < 120) {
        error = "plot size " + std::to_string(o.width) + " x " + std::to_string(o.height) + " is below 200 x 120";
        return false;
    }
    if (!std::isfinite(o.x_first) || !std::isfinite(o.x_step) || !(o.x_step > 0)) {
        error = "x_first must be finite and x_step positive";
        return false;
    }
    std::size_t n = 0;
    double y_lo = std::numeric_limits<double>::infinity(), y_hi = -y_lo;
    for (const plot_series& s : series) {
        n = std::max(n, s.values.size());
        for (double v : s.values)
            if (std::isfinite(v)) {
                y_lo = std::min(y_lo, v);
                y_hi = std::max(y_hi, v);
            }
    }
    if (!std::isfinite(y_lo)) y_lo = y_hi = 0; // no values at all: an empty plot
    if (o.y_from_zero) {
        y_lo = std::min(y_lo, 0.0);
        y_hi = std::max(y_hi, 0.0);
    }
    const double x_lo = o.x_first, x_hi = o.x_first + o.x_step * double(n > 1 ? n - 1 : 1);
    const std::vector<double> xt = nice_ticks(x_lo, x_hi, 8), yt = nice_ticks(y_lo, y_hi, 5);
    const double xa = xt.front(), xb = xt.back(), ya = yt.front(), yb = yt.back();

    // Plot area: margins for tick labels, axis titles, title and the legend line.
    const double left = 70, right = o.width - 20.0, top = o.title.empty() ? 36.0 : 56.0, bottom = o.height - 50.0;
    auto px = [&](double x) { return left + (x - xa) / (xb - xa) * (right - left); };
    auto py = [&](double y) { return bottom - (y - ya) / (yb - ya) * (bottom - top); };

    std::string s;
    s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + std::to_string(o.width) +
         "\" height=\"" + std::to_string(o.height) + "\" viewBox=\"0 0 " + std::to_string(o.width) + " " +
         std::to_string(o.height) + "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    if (!o.title.empty())
        s += "<text class=\"title\" x=\"" + num(o.width / 2.0) +
             "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" + escape(o.title) + "</text>\n";
    // Grid and ticks.
    s += "<g class=\"grid\" stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
    for (double v : xt) s += "<line x1=\"" + num(px(v)) + "\" y1=\"" + num(top) + "\" x2=\"" + num(px(v)) + "\" y2=\"" + num(bottom) + "\"/>\n";
    for (double v : yt) s += "<line x1=\"" + num(left) + "\" y1=\"" + num(py(v)) + "\" x2=\"" + num(right) + "\" y2=\"" + num(py(v)) + "\"/>\n";
    s += "</g>\n";
    s += "<rect class=\"frame\" x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(right - left) +
         "\" height=\"" + num(bottom - top) + "\" fill=\"none\" stroke=\"#333\" stroke-width=\"1\"/>\n";
    const double x_step_tick = xt.size() > 1 ? xt[1] - xt[0] : 1, y_step_tick = yt.size() > 1 ? yt[1] - yt[0] : 1;
    s += "<g class=\"x-ticks\" text-anchor=\"middle\">\n";
    for (double v : xt) {
        s += "<line x1=\"" + num(px(v)) + "\" y1=\"" + num(bottom) + "\" x2=\"" + num(px(v)) + "\" y2=\"" + num(bottom + 5) + "\" stroke=\"#333\"/>";
        s += "<text x=\"" + num(px(v)) + "\" y=\"" + num(bottom + 18) + "\">" + tick_label(v, x_step_tick) + "</text>\n";
    }
    s += "</g>\n<g class=\"y-ticks\" text-anchor=\"end\">\n";
    for (double v : yt) {
        s += "<line x1=\"" + num(left - 5) + "\" y1=\"" + num(py(v)) + "\" x2=\"" + num(left) + "\" y2=\"" + num(py(v)) + "\" stroke=\"#333\"/>";
        s += "<text x=\"" + num(left - 8) + "\" y=\"" + num(py(v) + 4) + "\">" + tick_label(v, y_step_tick) + "</text>\n";
    }
    s += "</g>\n";
    s += "<text class=\"x-label\" x=\"" + num((left + right) / 2) + "\" y=\"" + num(o.height - 12.0) +
         "\" text-anchor=\"middle\">" + escape(o.x_label) + "</text>\n";
    s += "<text class=\"y-label\" x=\"16\" y=\"" + num((top + bottom) / 2) + "\" text-anchor=\"middle\" transform=\"rotate(-90 16 " +
         num((top + bottom) / 2) + ")\">" + escape(o.y_label) + "</text>\n";
    // Series: one polyline per unbroken run of finite values (a lone value: a dot).
    std::size_t next_colour = 0;
    std::vector<std::string> colours;
    for (const plot_series& ser : series) {
        const std::string colour =
            ser.color.empty() ? palette[next_colour++ % (sizeof palette / sizeof palette[0])] : escape(ser.color);
        colours.push_back(colour);
        s += "<g class=\"series\" data-name=\"" + escape(ser.name) + "\" stroke=\"" + colour +
             "\" fill=\"none\" stroke-width=\"1.5\" stroke-linejoin=\"round\">\n";
        std::string run;
        std::size_t run_len = 0;
        auto flush = [&] {
            if (run_len == 1) {
                const std::size_t sp = run.find(',');
                s += "<circle cx=\"" + run.substr(0, sp) + "\" cy=\"" + run.substr(sp + 1, run.size() - sp - 2) +
                     "\" r=\"1.5\" fill=\"" + colour + "\"/>\n";
            } else if (run_len > 1) {
                s += "<polyline points=\"" + run.substr(0, run.size() - 1) + "\"/>\n";
            }
            run.clear();
            run_len = 0;
        };
        for (std::size_t k = 0; k < ser.values.size(); ++k) {
            const double v = ser.values[k];
            if (!std::isfinite(v)) {
                flush();
                continue;
            }
            run += num(px(o.x_first + o.x_step * double(k)), 7) + "," + num(py(v), 7) + " ";
            ++run_len;
        }
        flush();
        s += "</g>\n";
    }
    // Legend: one row above the plot area, right-aligned entries laid out from the left.
    s += "<g class=\"legend\">\n";
    double lx = left;
    for (std::size_t i = 0; i < series.size(); ++i) {
        const double ly = top - 10;
        s += "<line x1=\"" + num(lx) + "\" y1=\"" + num(ly) + "\" x2=\"" + num(lx + 22) + "\" y2=\"" + num(ly) +
             "\" stroke=\"" + colours[i] + "\" stroke-width=\"2.5\"/>";
        s += "<text x=\"" + num(lx + 27) + "\" y=\"" + num(ly + 4) + "\">" + escape(series[i].name) + "</text>\n";
        lx += 40 + 7.0 * double(series[i].name.size());
    }
    s += "</g>\n</svg>\n";
    svg = std::move(s);
    return true;
}

bool write_plot_svg(const std::string& path, std::span<const plot_series> series, std::string& error,
                    const plot_options& options) {
    std::string svg;
    if (!plot_svg(series, svg, error, options)) {
        error = "cannot write " + path + ": " + error;
        return false;
    }
    return detail::write_file_atomic(path, svg, error);
}

} // namespace silo::io
