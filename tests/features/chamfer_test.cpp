// chamfer: Eq. 1 and Eq. 3 against an O(N*M) reference, sampling, clamping, chain codes.
#include <doctest/doctest.h>

#include "contour/mask_fixture.hpp"
#include "silo/contour/chain_code.hpp"
#include "silo/contour/trace_contour.hpp"
#include "silo/features/chamfer.hpp"
#include "silo/features/distance_transform.hpp"

#include <cmath>
#include <limits>
#include <vector>

using silo::point2f;
using silo::point2i;

namespace {

constexpr int W = 40, H = 30;

struct dt_image {
    std::vector<float> d = std::vector<float>(static_cast<std::size_t>(W * H));
    silo::float_view view() const { return silo::float_view(d.data(), W, H); }
};

dt_image dt_of(const std::vector<point2i>& pts) {
    dt_image img;
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(W, H));
    REQUIRE(silo::distance_transform(pts, ws, silo::mutable_float_view(img.d.data(), W, H)) == silo::dt_status::ok);
    return img;
}

template <class P>
double min_dist(P p, const std::vector<point2i>& b) {
    double best = std::numeric_limits<double>::infinity();
    for (const point2i q : b) best = std::fmin(best, std::hypot(static_cast<double>(p.x) - q.x, static_cast<double>(p.y) - q.y));
    return best;
}

// Eq. 1 by brute force, O(#A * #B).
double xi(const std::vector<point2i>& a, const std::vector<point2i>& b) {
    double s = 0;
    for (const point2i p : a) s += min_dist(p, b);
    return s;
}

std::vector<point2i> random_points(silo::test::rng& g, int n) {
    std::vector<point2i> v;
    for (int i = 0; i < n; ++i) v.push_back({g.below(W), g.below(H)});
    return v;
}

} // namespace

TEST_CASE("features: chamfer - one-way and symmetric sums match the O(N*M) reference") {
    silo::test::rng g(1234);
    std::vector<std::byte> ws(silo::distance_transform_workspace_bytes(W, H));
    std::vector<float> scratch(static_cast<std::size_t>(W * H));
    for (int iter = 0; iter < 60; ++iter) {
        const std::vector<point2i> a = random_points(g, 1 + g.below(60));
        const std::vector<point2i> b = random_points(g, 1 + g.below(60));
        const dt_image da = dt_of(a), db = dt_of(b);
        const double ab = xi(a, b), ba = xi(b, a);
        CAPTURE(iter);
        CHECK(silo::chamfer_sum(db.view(), a) == doctest::Approx(ab).epsilon(1e-5));
        CHECK(silo::chamfer_mean(db.view(), a) == doctest::Approx(ab / static_cast<double>(a.size())).epsilon(1e-5));
        CHECK(silo::symmetric_chamfer_sum(da.view(), a, db.view(), b) == doctest::Approx(ab + ba).epsilon(1e-5));
        CHECK(silo::symmetric_chamfer_mean(da.view(), a, db.view(), b) ==
              doctest::Approx(ab / static_cast<double>(a.size()) + ba / static_cast<double>(b.size())).epsilon(1e-5));
        const silo::chamfer_result r = silo::symmetric_chamfer(a, b, ws, silo::mutable_float_view(scratch.data(), W, H));
        REQUIRE(r.ok());
        CHECK(r.sum == doctest::Approx(ab + ba).epsilon(1e-5));
        CHECK(r.mean == doctest::Approx(ab / static_cast<double>(a.size()) + ba / static_cast<double>(b.size())).epsilon(1e-5));
        // Integer points read exactly with either float sampling mode too.
        std::vector<point2f> af;
        for (const point2i p : a) af.push_back(silo::to_point2f(p));
        CHECK(silo::chamfer_sum(db.view(), af, silo::chamfer_sampling::nearest) == doctest::Approx(ab).epsilon(1e-5));
        CHECK(silo::chamfer_sum(db.view(), af, silo::chamfer_sampling::bilinear) == doctest::Approx(ab).epsilon(1e-5));
    }
}

TEST_CASE("features: chamfer - bilinear sampling of sub-pixel points") {
    silo::test::rng g(99);
    const std::vector<point2i> b = random_points(g, 25);
    const dt_image db = dt_of(b);
    for (int k = 0; k < 300; ++k) {
        const point2f p{static_cast<float>(g.uniform() * (W - 1)), static_cast<float>(g.uniform() * (H - 1))};
        const int x0 = static_cast<int>(std::floor(p.x)), y0 = static_cast<int>(std::floor(p.y));
        const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
        const double fx = static_cast<double>(p.x) - x0, fy = static_cast<double>(p.y) - y0;
        auto ref = [&](int x, int y) { return min_dist(point2i{x, y}, b); };
        const double expected = (1 - fx) * (1 - fy) * ref(x0, y0) + fx * (1 - fy) * ref(x1, y0) + (1 - fx) * fy * ref(x0, y1) + fx * fy * ref(x1, y1);
        const float got = silo::sample_distance(db.view(), p.x, p.y);
        CHECK(got == doctest::Approx(expected).epsilon(1e-4));
        // The true point-to-set distance is 1-Lipschitz, so interpolation is within half a diagonal.
        CHECK(std::fabs(got - min_dist(p, b)) <= std::sqrt(0.5) + 1e-4);
        const float near = silo::sample_distance(db.view(), p.x, p.y, silo::chamfer_sampling::nearest);
        CHECK(near == db.d[static_cast<std::size_t>(static_cast<int>(std::floor(p.y + 0.5f)) * W + static_cast<int>(std::floor(p.x + 0.5f)))]);
    }
}

TEST_CASE("features: chamfer - points outside the image are clamped to its border") {
    const std::vector<point2i> b = {{10, 10}, {30, 20}};
    const dt_image db = dt_of(b);
    auto at = [&](int x, int y) { return db.d[static_cast<std::size_t>(y * W + x)]; };
    CHECK(silo::sample_distance(db.view(), -5, 3) == at(0, 3));
    CHECK(silo::sample_distance(db.view(), 1000, 1000) == at(W - 1, H - 1));
    CHECK(silo::sample_distance(db.view(), -3.5f, 12.0f) == at(0, 12));
    CHECK(silo::sample_distance(db.view(), 50.0f, -2.0f, silo::chamfer_sampling::nearest) == at(W - 1, 0));
    CHECK(silo::sample_distance(db.view(), 2.4f, 5.6f, silo::chamfer_sampling::nearest) == at(2, 6));
    CHECK(std::isinf(silo::sample_distance(db.view(), std::nanf(""), 1.0f)));
    const std::vector<point2i> outside = {{-100, -100}};
    CHECK(silo::chamfer_sum(db.view(), outside) == at(0, 0));
}

TEST_CASE("features: chamfer - sampling along a chain code equals sampling the decoded points") {
    silo::test::test_mask m(W, H);
    m.fill_rect(8, 5, 20, 22);
    m.fill_rect(20, 12, 30, 16);
    std::vector<std::byte> tws(silo::trace_contour_workspace_bytes(W, H));
    std::vector<point2i> a(2000);
    const auto tr = silo::trace_contour(m.view(), tws, a);
    REQUIRE(tr.ok());
    a.resize(tr.written);
    std::vector<std::uint8_t> codes(a.size());
    REQUIRE(silo::encode_chain_code(a, codes).ok());

    silo::test::rng g(3);
    const std::vector<point2i> b = random_points(g, 30);
    const dt_image db = dt_of(b);
    CHECK(silo::chamfer_sum_chain(db.view(), a[0], codes) == doctest::Approx(silo::chamfer_sum(db.view(), a)).epsilon(1e-6));
    std::vector<point2i> shifted;
    for (const point2i p : a) shifted.push_back({p.x + 3, p.y - 2});
    CHECK(silo::chamfer_sum_chain(db.view(), a[0], codes, {3, -2}) == doctest::Approx(silo::chamfer_sum(db.view(), shifted)).epsilon(1e-6));
    CHECK(silo::chamfer_sum_chain(db.view(), {4, 4}, {}) == db.d[4 * W + 4]); // a lone pixel
}

TEST_CASE("features: chamfer - identity is zero and the one-way distance is asymmetric") {
    silo::test::rng g(8);
    const std::vector<point2i> a = random_points(g, 40);
    const std::vector<point2i> sub(a.begin(), a.begin() + 5);
    const dt_image da = dt_of(a), ds = dt_of(sub);
    CHECK(silo::chamfer_sum(da.view(), a) == 0.0f);
    CHECK(silo::chamfer_sum(da.view(), sub) == 0.0f); // every point of the subset is in A
    CHECK(silo::chamfer_sum(ds.view(), a) > 0.0f);    // but not the other way round
}

TEST_CASE("features: chamfer - empty sets and empty or seedless maps") {
    const std::vector<point2i> b = {{5, 5}};
    const dt_image db = dt_of(b);
    CHECK(silo::chamfer_sum(db.view(), std::span<const point2i>{}) == 0.0f);
    CHECK(silo::chamfer_mean(db.view(), std::span<const point2f>{}) == 0.0f);
    const std::vector<point2i> a = {{1, 1}};
    CHECK(std::isinf(silo::chamfer_sum(silo::float_view{}, a)));
    const dt_image none = dt_of({});
    CHECK(std::isinf(silo::chamfer_sum(none.view(), a)));
    const std::vector<point2f> af = {{1.5f, 1.5f}};
    CHECK(std::isinf(silo::chamfer_sum(none.view(), af))); // inf, not NaN
    std::vector<std::byte> small(4);
    std::vector<float> scratch(static_cast<std::size_t>(W * H));
    CHECK(silo::symmetric_chamfer(a, b, small, silo::mutable_float_view(scratch.data(), W, H)).status ==
          silo::dt_status::workspace_too_small);
}
