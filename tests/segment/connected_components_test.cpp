// label_components: 4 / 8 connectivity, raster-order labels, stats, against a flood fill.
#include <doctest/doctest.h>

#include "silo/segment/connected_components.hpp"

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

struct labelled {
    silo::cc_result result;
    std::vector<std::int32_t> labels;
    std::vector<silo::component_stats> stats;
};

labelled label(const std::vector<std::uint8_t>& mask, int w, int h, silo::connectivity conn, std::size_t nstats = 64) {
    labelled l;
    l.labels.assign(mask.size(), -7);
    l.stats.resize(nstats);
    std::vector<std::byte> ws(silo::connected_components_workspace_bytes(w, h));
    l.result = silo::label_components(silo::mask_view(mask.data(), w, h), silo::mutable_index_view(l.labels.data(), w, h),
                                      ws, conn, l.stats);
    return l;
}

std::vector<std::uint8_t> from_rows(const std::vector<std::string>& rows) {
    std::vector<std::uint8_t> m;
    for (const auto& r : rows)
        for (char c : r) m.push_back(c == '#' ? 255 : 0);
    return m;
}

// Reference: flood fill, components numbered in raster order of their first pixel.
std::vector<std::int32_t> flood(const std::vector<std::uint8_t>& m, int w, int h, bool eight, int& count) {
    std::vector<std::int32_t> lab(m.size(), 0);
    count = 0;
    std::vector<int> stack;
    for (int i = 0; i < w * h; ++i) {
        if (!m[static_cast<std::size_t>(i)] || lab[static_cast<std::size_t>(i)]) continue;
        ++count;
        stack.push_back(i);
        lab[static_cast<std::size_t>(i)] = count;
        while (!stack.empty()) {
            const int p = stack.back();
            stack.pop_back();
            const int px = p % w, py = p / w;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if ((dx == 0 && dy == 0) || (!eight && dx != 0 && dy != 0)) continue;
                    const int qx = px + dx, qy = py + dy;
                    if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                    const std::size_t q = static_cast<std::size_t>(qy * w + qx);
                    if (m[q] && !lab[q]) {
                        lab[q] = count;
                        stack.push_back(static_cast<int>(q));
                    }
                }
        }
    }
    return lab;
}

} // namespace

TEST_CASE("segment: connected components by 4 and by 8 connectivity") {
    const std::vector<std::string> rows = {
        "##...#",
        "##..#.",
        "....#.",
        "#.....",
    };
    const auto m = from_rows(rows);
    const auto four = label(m, 6, 4, silo::connectivity::four);
    REQUIRE(four.result.status == silo::cc_status::ok);
    CHECK(four.result.count == 4); // square, (5,0), the (4,1)-(4,2) bar, (0,3)
    CHECK(four.labels[0] == 1);
    CHECK(four.labels[5] == 2);
    CHECK(four.labels[6 + 4] == 3);
    CHECK(four.labels[18] == 4);
    CHECK(four.labels[2] == 0);
    CHECK(four.stats[0].area == 4);
    CHECK(four.stats[2].area == 2);
    CHECK(four.stats[2].x0 == 4);
    CHECK(four.stats[2].y0 == 1);
    CHECK(four.stats[2].x1 == 4);
    CHECK(four.stats[2].y1 == 2);
    const auto eight = label(m, 6, 4, silo::connectivity::eight);
    CHECK(eight.result.count == 3); // (5,0) joins the bar diagonally
    CHECK(eight.stats[1].area == 3);
    CHECK(eight.stats[1].x0 == 4);
    CHECK(eight.stats[1].x1 == 5);
}

TEST_CASE("segment: connected components merge a U shape (union-find across rows)") {
    const auto m = from_rows({
        "#...#.#",
        "#...#.#",
        "#####.#",
        "#.....#",
        "#######",
    });
    const auto l = label(m, 7, 5, silo::connectivity::four);
    REQUIRE(l.result.count == 1);
    CHECK(l.stats[0].area == 21);
    CHECK(l.stats[0].x1 == 6);
    CHECK(l.stats[0].y1 == 4);
}

TEST_CASE("segment: connected components agree with a flood fill on random masks") {
    std::mt19937 rng(12345);
    for (int k = 0; k < 40; ++k) {
        const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 30);
        const auto density = 30 + rng() % 50;
        std::vector<std::uint8_t> m(static_cast<std::size_t>(w * h));
        for (auto& v : m) v = (rng() % 100) < density ? 1 : 0;
        for (const bool eight : {false, true}) {
            int count = 0;
            const auto ref = flood(m, w, h, eight, count);
            const auto l = label(m, w, h, eight ? silo::connectivity::eight : silo::connectivity::four,
                                 silo::max_components(w, h));
            REQUIRE(l.result.status == silo::cc_status::ok);
            CHECK(l.result.count == count);
            CHECK(l.labels == ref);
        }
    }
}

TEST_CASE("segment: connected components worst case and limits") {
    // Checkerboard under 4-connectivity: every foreground pixel is its own component.
    const int w = 7, h = 5;
    std::vector<std::uint8_t> m(static_cast<std::size_t>(w * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m[static_cast<std::size_t>(y * w + x)] = (x + y) % 2 == 0 ? 1 : 0;
    const auto l = label(m, w, h, silo::connectivity::four, silo::max_components(w, h));
    REQUIRE(l.result.status == silo::cc_status::ok);
    CHECK(l.result.count == 18);
    CHECK(static_cast<std::size_t>(l.result.count) <= silo::max_components(w, h));
    const auto e = label(m, w, h, silo::connectivity::eight);
    CHECK(e.result.count == 1);
    // A stats span that is too short: labels still complete, status says so.
    const auto s = label(m, w, h, silo::connectivity::four, 5);
    CHECK(s.result.status == silo::cc_status::too_many_components);
    CHECK(s.result.count == 18);
    CHECK(s.labels[static_cast<std::size_t>(4 * w + 6)] == 18);
    // Workspace too small, views wrong.
    std::vector<std::int32_t> lab(m.size());
    std::vector<std::byte> tiny(8);
    CHECK(silo::label_components(silo::mask_view(m.data(), w, h), silo::mutable_index_view(lab.data(), w, h), tiny).status ==
          silo::cc_status::workspace_too_small);
    std::vector<std::byte> ws(silo::connected_components_workspace_bytes(w, h));
    CHECK(silo::label_components(silo::mask_view(m.data(), w, h), silo::mutable_index_view(lab.data(), w, h - 1), ws).status ==
          silo::cc_status::size_mismatch);
    CHECK(silo::label_components(silo::mask_view(nullptr, w, h), silo::mutable_index_view(lab.data(), w, h), ws).status ==
          silo::cc_status::bad_view);
    // Empty mask: no components, all labels zero.
    std::vector<std::uint8_t> zero(m.size(), 0);
    const auto z = label(zero, w, h, silo::connectivity::eight);
    CHECK(z.result.count == 0);
    for (const auto v : z.labels) CHECK(v == 0);
}

TEST_CASE("segment: connected components on a sub-view with a stride") {
    // A 4 x 3 window inside a 6 x 5 buffer.
    std::vector<std::uint8_t> buf(30, 255); // everything outside the window is foreground
    const int stride = 6;
    for (int y = 1; y <= 3; ++y)
        for (int x = 1; x <= 4; ++x) buf[static_cast<std::size_t>(y * stride + x)] = 0;
    buf[static_cast<std::size_t>(1 * stride + 1)] = 255;
    buf[static_cast<std::size_t>(3 * stride + 4)] = 255;
    std::vector<std::int32_t> lab(30, -1);
    std::vector<std::byte> ws(silo::connected_components_workspace_bytes(4, 3));
    const auto r = silo::label_components(silo::mask_view(buf.data() + stride + 1, 4, 3, stride),
                                          silo::mutable_index_view(lab.data() + stride + 1, 4, 3, stride), ws,
                                          silo::connectivity::eight);
    CHECK(r.count == 2);
    CHECK(lab[0] == -1); // outside the window: untouched
    CHECK(lab[static_cast<std::size_t>(1 * stride + 1)] == 1);
    CHECK(lab[static_cast<std::size_t>(3 * stride + 4)] == 2);
}
