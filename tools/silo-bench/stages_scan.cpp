// silo-bench's stages on the lookup and the chain: the scan kernels over 10^4..10^6 library
// views, one Viterbi step, spline smoothing.
#include "bench.hpp"

#include "silo/features/distance_transform.hpp"
#include "silo/features/silhouette_descriptor.hpp"
#include "silo/library/scan_kernels.hpp"
#include "silo/track/spline_smooth.hpp"
#include "silo/track/viterbi.hpp"

#include <cmath>
#include <random>
#include <span>

namespace silo::bench {

namespace {

// --- lookup scan ------------------------------------------------------------------------

using sad_fn = void (*)(const silo::silhouette_descriptor*, std::size_t, const std::uint8_t*, std::uint16_t*) noexcept;

// Both kernels block by block (scan_scores_batch's pattern) with chosen variants.
void fused(sad_fn t, sad_fn ch, const silo::silhouette_descriptor* v, std::size_t n, const std::uint8_t* q,
           const std::uint8_t* grid, std::uint16_t* ot, std::uint16_t* oc) {
    for (std::size_t b = 0; b < n; b += silo::scan_block_views) {
        const std::size_t k = std::min(silo::scan_block_views, n - b);
        t(v + b, k, q, ot + b);
        ch(v + b, k, grid, oc + b);
    }
}

// The chamfer grid of a descriptor's own border: distance transform in 1/200-height cells, clamped to 255.
std::vector<std::uint8_t> grid_of(const silo::silhouette_descriptor& d) {
    const int side = static_cast<int>(silo::chamfer_grid_side);
    std::vector<silo::point2i> seeds;
    for (const auto& b : d.border) seeds.push_back({b[0] + 128, b[1] + 128});
    std::vector<float> dist(silo::chamfer_grid_bytes);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(side, side));
    silo::distance_transform(seeds, ws, silo::mutable_float_view(dist.data(), side, side));
    std::vector<std::uint8_t> g(silo::chamfer_grid_bytes);
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<std::uint8_t>(std::min(255.0f, std::round(dist[i])));
    return g;
}

} // namespace

void stage_scan(context& c, stage_report& r) {
    std::vector<silo::silhouette_descriptor> src;
    std::string what;
    if (!c.library.empty()) {
        const auto v = c.library.views();
        src.assign(v.begin(), v.end());
        what = "the VIEW records of " + c.opt.library + " (" + std::to_string(v.size()) + " views)";
    } else {
        std::mt19937 rng(3);
        src.resize(4096);
        for (auto& d : src) {
            for (auto& t : d.turning) t = static_cast<std::uint8_t>(118 + rng() % 21);
            for (auto& b : d.border) {
                b[0] = static_cast<std::int8_t>(int(rng() % 81) - 40);
                b[1] = static_cast<std::int8_t>(int(rng() % 201) - 100);
            }
        }
        what = "4096 random views (no --library given)";
    }
    if (src.empty()) {
        r.status = "skipped";
        r.note = "the library has no views";
        return;
    }
    std::vector<std::size_t> sizes = {10000, 100000, 1000000};
    if (c.opt.quick) sizes = {10000};
    while (!sizes.empty() && sizes.back() > c.opt.max_views) sizes.pop_back();
    if (sizes.empty()) sizes.push_back(std::max<std::size_t>(c.opt.max_views, 1));
    const std::size_t nmax = sizes.back();
    std::vector<silo::silhouette_descriptor> views(nmax);
    for (std::size_t i = 0; i < nmax; ++i) views[i] = src[i % src.size()];
    // Query: a view from the middle of the library, slightly perturbed; grid from its border.
    silo::silhouette_descriptor q = src[src.size() / 2];
    for (std::size_t i = 0; i < silo::descriptor_turning_samples; i += 5) q.turning[i] = static_cast<std::uint8_t>(q.turning[i] ^ 1);
    const std::vector<std::uint8_t> grid = grid_of(q);
    std::vector<std::uint16_t> ot(nmax), oc(nmax);
    const double bw = bandwidth(c);
    constexpr double rec = sizeof(silo::silhouette_descriptor);
    const double budget = c.opt.quick ? 0.02 : 0.4;

    r.table_title = std::string("scan_scores_batch (turning SAD: ") + silo::turning_sad_variant() +
                    ", chamfer: " + silo::border_chamfer_variant() + ") by library size";
    r.columns = {"views", "views_per_s", "bytes_per_s", "fraction_of_read_bandwidth"};
    for (const std::size_t n : sizes) {
        const double s = best_seconds([&] { silo::scan_scores_batch(views.data(), n, q.turning, grid.data(), ot.data(), oc.data()); },
                                      3, budget);
        r.rows.push_back({dbl(n), dbl(n) / s, dbl(n) * rec / s, dbl(n) * rec / s / bw});
    }
    // Variants at the largest size (the dispatch choice in scan_kernels.hpp rests on these).
    struct variant {
        const char* key;
        sad_fn t, ch; // null: that kernel is not run
    };
    std::vector<variant> vs = {
        {"portable", silo::turning_sad_batch_portable, silo::border_chamfer_batch_portable},
        {"dispatch", silo::turning_sad_batch, silo::border_chamfer_batch},
        {"turning_portable", silo::turning_sad_batch_portable, nullptr},
        {"chamfer_portable", nullptr, silo::border_chamfer_batch_portable},
        {"chamfer_scalar", nullptr, silo::border_chamfer_batch_scalar},
    };
#if SILO_SCAN_X86
    if (silo::scan_isa_detect() >= silo::scan_isa::avx2) {
        vs.push_back({"turning_avx2", silo::turning_sad_batch_avx2, nullptr});
        vs.push_back({"chamfer_avx2_gather", nullptr, silo::border_chamfer_batch_avx2});
        vs.push_back({"avx2_sad_scalar_chamfer", silo::turning_sad_batch_avx2, silo::border_chamfer_batch_scalar});
        vs.push_back({"avx2_sad_gather_chamfer", silo::turning_sad_batch_avx2, silo::border_chamfer_batch_avx2});
    }
    if (silo::scan_isa_detect() >= silo::scan_isa::avx512bw) {
        vs.push_back({"turning_avx512bw", silo::turning_sad_batch_avx512bw, nullptr});
        vs.push_back({"avx512_sad_scalar_chamfer", silo::turning_sad_batch_avx512bw, silo::border_chamfer_batch_scalar});
    }
#endif
    const std::size_t n = nmax;
    for (const variant& v : vs) {
        double s = 0;
        if (v.t && v.ch)
            s = best_seconds([&] { fused(v.t, v.ch, views.data(), n, q.turning, grid.data(), ot.data(), oc.data()); }, 3, budget);
        else if (v.t)
            s = best_seconds([&] { v.t(views.data(), n, q.turning, ot.data()); }, 3, budget);
        else
            s = best_seconds([&] { v.ch(views.data(), n, grid.data(), oc.data()); }, 3, budget);
        r.add(std::string(v.key) + "_views_per_s", dbl(n) / s, "views/s");
    }
    // lookup_scan's current pattern: each kernel over the whole range (two passes over memory).
    const double two = best_seconds(
        [&] {
            silo::turning_sad_batch(views.data(), n, q.turning, ot.data());
            silo::border_chamfer_batch(views.data(), n, grid.data(), oc.data());
        },
        3, budget);
    r.add("two_pass_views_per_s", dbl(n) / two, "views/s");
    const auto& last = r.rows.back();
    r.add("views_per_s", last[1], "views/s");
    r.add("bytes_per_s", last[2], "B/s");
    r.add("fraction_of_read_bandwidth", last[3], "");
    r.add("read_bytes_per_s", bw, "B/s");
    r.add("descriptor_bytes", rec, "B");
    r.note = what + ", replicated in memory; bytes are whole 248-byte records; variants at " + std::to_string(n) +
             " views; scores only (ranking is lookup.hpp's)";
}

// --- Viterbi step (K = 100) -----------------------------------------------------------

void stage_viterbi(context& c, stage_report& r) {
    constexpr std::size_t K = 100;
    using vit = silo::viterbi<K>;
    std::vector<vit::frame_record> storage(64);
    vit v(storage);
    std::mt19937 rng(5);
    std::vector<float> trans(K * K), unary(K * 64);
    for (auto& t : trans) t = static_cast<float>(rng() % 1000) * 0.01f;
    for (auto& u : unary) u = static_cast<float>(rng() % 1000) * 0.01f;
    std::int32_t fixed[64];
    const std::size_t steps = c.opt.quick ? 200 : 2000;
    bool ok = true;
    const double s = best_seconds(
        [&] {
            v.reset();
            for (std::size_t f = 0; f < steps; ++f) {
                const std::span<const float> u(unary.data() + (f % 64) * K, K);
                ok = ok && v.push(u, [&](std::size_t i, std::size_t j, std::size_t) { return trans[i * K + j]; }) ==
                               silo::viterbi_status::ok;
                v.commit(30, fixed);
            }
        },
        3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        return;
    }
    r.add("steps_per_s", dbl(steps) / s, "frames/s");
    r.note = "push (K = 100 candidates, 10^4 transitions from a table) + commit(delay 30) per frame; "
             "the tracker's transition cost (pose distance) is not included";
}

// --- spline smoothing -------------------------------------------------------------------

void stage_smooth(context& c, stage_report& r) {
    constexpr std::size_t n = 300, d = silo::library_parameter_count;
    std::vector<double> values(n * d), out(n * d), coeffs(silo::spline_coefficient_count(n, d));
    std::mt19937 rng(6);
    for (std::size_t i = 0; i < n * d; ++i) values[i] = std::sin(dbl(i) * 0.01) + 0.01 * static_cast<double>(rng() % 100);
    bool ok = true;
    const double s = best_seconds([&] { ok = ok && silo::smooth_spline(values, n, d, coeffs, out) == silo::spline_status::ok; },
                                  3, c.opt.quick ? 0 : 0.5);
    if (!ok) {
        r.status = "failed";
        return;
    }
    r.add("frames_per_s", dbl(n) / s, "frames/s");
    r.note = "smooth_spline of 300 frames x 38 parameters (blocks of 11, overlap 5)";
}

} // namespace silo::bench
