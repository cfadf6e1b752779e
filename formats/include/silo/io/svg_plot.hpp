// silo/io/svg_plot.hpp - per-frame series (tracking energy, IoU, ...) as an SVG line plot.
//
// What: one or more named series of values over frames -> SVG 1.1 text: a
//   frame with axes, "nice" ticks (1, 2, 5 x 10^k) with labels on both axes,
//   axis titles, an optional title, one polyline per series in its own colour
//   and a legend.  Non-finite values (a frame the tracker lost) break the line,
//   so gaps show as gaps.  The x value of sample k is x_first + k * x_step
//   (frames by default).  The plot area's x and y ranges are the tick range that
//   covers the data, so the outermost tick labels sit on the plot frame.
// Readable by browsers and Inkscape; every text is XML-escaped.
// Errors: false with `error` (no series, sizes too small) / for the file writer
//   also a file that cannot be written (atomic: temporary file, then rename).
// Memory: allocates the text.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace silo::io {

struct plot_series {
    std::string name;
    std::vector<double> values;  ///< one per frame; NaN = no value (a gap)
    std::string color;           ///< an SVG colour ("#1f77b4"); empty: the next of a fixed palette
};

struct plot_options {
    int width = 900, height = 360; ///< pixels (>= 200 x 120)
    std::string title;
    std::string x_label = "frame";
    std::string y_label = "energy";
    double x_first = 0, x_step = 1;
    bool y_from_zero = true;       ///< include 0 in the y range (energies are >= 0)
};

/// The SVG text.
bool plot_svg(std::span<const plot_series> series, std::string& svg, std::string& error,
              const plot_options& options = {});

/// plot_svg, then write `path` atomically.
bool write_plot_svg(const std::string& path, std::span<const plot_series> series, std::string& error,
                    const plot_options& options = {});

/// Tick positions covering [lo, hi] at a 1-2-5 step giving about `target` intervals;
/// the first tick <= lo and the last >= hi.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

} // namespace silo::io
