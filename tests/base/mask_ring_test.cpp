// silo/base/mask_ring.hpp: masks packed a bit a pixel come back as they went in, for the last N
// frames only; the edge flag says whether the silhouette touches the image's border.
#include "silo/base/mask_ring.hpp"

#include <doctest/doctest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

TEST_CASE("base: mask_ring keeps the last N masks a bit a pixel, with their edge flags") {
    const int w = 13, h = 7; // 91 pixels: not a whole number of words
    const std::size_t n = 3;
    std::vector<std::byte> storage(silo::mask_ring::storage_bytes(w, h, n));
    silo::mask_ring ring;
    CHECK_FALSE(ring.reset(std::span<std::byte>(storage).first(storage.size() - 1), w, h, n));
    REQUIRE(ring.reset(storage, w, h, n));
    auto make = [&](int f) {
        std::vector<std::uint8_t> m(std::size_t(w) * h, 0);
        for (int y = 1; y < h - 1; ++y)
            for (int x = 1; x < w - 1; ++x)
                if ((x * 7 + y * 3 + f) % 5 < 2) m[std::size_t(y) * w + x] = std::uint8_t(1 + (x + f) % 200); // any nonzero
        if (f % 2) m[std::size_t(h - 1) * w + 4] = 9;                                                        // odd frames touch the bottom
        return m;
    };
    std::vector<std::vector<std::uint8_t>> in;
    for (int f = 0; f < 5; ++f) {
        in.push_back(make(f));
        REQUIRE(ring.push({in.back().data(), w, h}));
    }
    CHECK(ring.frames_pushed() == 5);
    std::vector<std::uint8_t> out(std::size_t(w) * h);
    for (std::size_t f = 0; f < 5; ++f) {
        CAPTURE(f);
        const bool held = f >= 2;
        CHECK(ring.holds(f) == held);
        CHECK(ring.unpack(f, {out.data(), w, h}) == held);
        if (!held) continue;
        for (std::size_t i = 0; i < out.size(); ++i) CHECK(out[i] == (in[f][i] ? 255 : 0));
        CHECK(ring.touches_edge(f) == (f % 2 == 1));
    }
    CHECK_FALSE(ring.holds(5));
    std::vector<std::uint8_t> other(std::size_t(w + 1) * h, 0);
    CHECK_FALSE(ring.push({other.data(), w + 1, h}));
    CHECK_FALSE(ring.unpack(4, {other.data(), w + 1, h}));
}
