// silo/base/insertion_sort.hpp - sort a few dozen elements in place, without std::sort.
//
// What: a stable insertion sort by `less`.  WHY: the chains sort at most a few dozen candidate
//   indices per frame; std::sort's introsort on such a small stack array makes GCC 12 warn of
//   out-of-bounds subscripts it never takes (-Warray-bounds, with -Werror), and costs more at
//   these sizes anyway.  O(n^2) compares at worst, none allocated.
#pragma once

#include <cstddef>
#include <utility>

namespace silo {

template <class T, class Less>
void insertion_sort(T* first, std::size_t n, Less&& less) noexcept {
    for (std::size_t i = 1; i < n; ++i) {
        T v = std::move(first[i]);
        std::size_t j = i;
        for (; j > 0 && less(v, first[j - 1]); --j) first[j] = std::move(first[j - 1]);
        first[j] = std::move(v);
    }
}

} // namespace silo
