#include <bit>
#include <charconv>
#include <string>
#include <utility>

#include "deltacast/swap_composite.h"
#include "swap_schedule.h"

namespace deltacast {
namespace detail {

Rect hull(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
              std::max(a.y1, b.y1)};
}

Rect canonical(const Rect& r) {
  return r.empty() ? Rect{} : r;
}

std::vector<Rect> pieces(const Rect& d, const SwapGroup& g) {
  const auto k = static_cast<std::int64_t>(g.members.size());
  std::vector<Rect> out(static_cast<std::size_t>(k));
  if (g.fold) {
    out[0] = canonical(d);
    return out;
  }
  const bool across_x = d.width() >= d.height();
  const std::int64_t length = across_x ? d.width() : d.height();
  for (std::int64_t t = 0; t < k; ++t) {
    const auto lo = static_cast<int>(t * length / k), hi = static_cast<int>((t + 1) * length / k);
    Rect r = d;
    if (across_x) {
      r.x0 = d.x0 + lo;
      r.x1 = d.x0 + hi;
    } else {
      r.y0 = d.y0 + lo;
      r.y1 = d.y0 + hi;
    }
    out[static_cast<std::size_t>(t)] = canonical(r);
  }
  return out;
}

namespace {

int largest_power_of_two(int n) {
  int m = 1;
  while (m <= n / 2) m *= 2;
  return m;
}

// Radix-k rounds over `count` participants, participant q being position position_of(q).
template <class F>
void radix_rounds(const std::vector<int>& factors, int count, F position_of, SwapSchedule& rounds) {
  int stride = 1;
  for (int k : factors) {
    std::vector<SwapGroup> round;
    for (int q = 0; q < count; ++q) {
      if ((q / stride) % k != 0) continue;
      SwapGroup g;
      for (int j = 0; j < k; ++j) g.members.push_back(position_of(q + j * stride));
      round.push_back(std::move(g));
    }
    rounds.push_back(std::move(round));
    stride *= k;
  }
  DELTACAST_CHECK_EQ(stride, count);
}

}  // namespace

SwapSchedule swap_schedule(const CompositeChoice& choice, int n) {
  DELTACAST_CHECK(n >= 1);
  SwapSchedule rounds;
  if (choice.scheme == CompositeScheme::RadixK) {
    check_composite_choice(choice, n);
    const std::vector<int> factors = choice.factors.empty() ? radix_k_factors(n) : choice.factors;
    radix_rounds(
        factors, n, [](int q) { return q; }, rounds);
  } else {
    DELTACAST_CHECK(choice.scheme == CompositeScheme::BinarySwap);
    const int m = largest_power_of_two(n);
    const int extra = n - m;
    if (extra > 0) {
      std::vector<SwapGroup> fold;
      for (int i = 0; i < extra; ++i) fold.push_back(SwapGroup{{2 * i, 2 * i + 1}, true});
      rounds.push_back(std::move(fold));
    }
    const std::vector<int> twos(
        static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(m))), 2);
    radix_rounds(
        twos, m, [extra](int q) { return q < extra ? 2 * q : q + extra; }, rounds);
  }
  return rounds;
}

std::vector<Rect> final_parts(const Rect& screen, const SwapSchedule& rounds, int n) {
  std::vector<Rect> part(static_cast<std::size_t>(n), canonical(screen));
  for (const auto& round : rounds) {
    for (const SwapGroup& g : round) {
      const std::vector<Rect> p = pieces(part[static_cast<std::size_t>(g.members[0])], g);
      for (std::size_t j = 0; j < g.members.size(); ++j) {
        part[static_cast<std::size_t>(g.members[j])] = p[j];
      }
    }
  }
  return part;
}

}  // namespace detail

CompositeChoice parse_composite_choice(std::string_view text) {
  const auto refuse = [&](const std::string& why) {
    throw UserError("compositing scheme '" + std::string(text) + "' " + why +
                    ": use direct, binary-swap, radix-k or radix-k:K1,K2,... (factors >= 2 whose "
                    "product is the rank count)");
  };
  if (text == "direct") return {CompositeScheme::Direct, {}};
  if (text == "binary-swap") return {CompositeScheme::BinarySwap, {}};
  if (text == "radix-k") return {CompositeScheme::RadixK, {}};
  constexpr std::string_view prefix = "radix-k:";
  if (text.substr(0, prefix.size()) != prefix) refuse("is not known");
  CompositeChoice choice{CompositeScheme::RadixK, {}};
  std::string_view rest = text.substr(prefix.size());
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    int k = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), k);
    if (item.empty() || ec != std::errc{} || end != item.data() + item.size() || k < 2) {
      refuse("has a factor '" + std::string(item) + "' that is not an integer >= 2");
    }
    choice.factors.push_back(k);
    if (choice.factors.size() > 64) refuse("has more than 64 factors");
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return choice;
}

std::string to_string(const CompositeChoice& choice) {
  switch (choice.scheme) {
    case CompositeScheme::Direct:
      return "direct";
    case CompositeScheme::BinarySwap:
      return "binary-swap";
    case CompositeScheme::RadixK: {
      std::string s = "radix-k";
      for (std::size_t i = 0; i < choice.factors.size(); ++i) {
        s.push_back(i == 0 ? ':' : ',');
        s.append(std::to_string(choice.factors[i]));
      }
      return s;
    }
  }
  return "unknown";
}

std::vector<int> radix_k_factors(int ranks) {
  DELTACAST_CHECK(ranks >= 1);
  constexpr int kTarget = 8;
  std::vector<int> factors;
  int left = ranks;
  while (left > 1) {
    int k = 0;
    if (left % kTarget == 0) {
      k = kTarget;
    } else {
      for (int f = kTarget - 1; f >= 2 && k == 0; --f) {
        if (left % f == 0) k = f;
      }
      for (int f = kTarget + 1; k == 0; ++f) {
        if (left % f == 0) k = f;
      }
    }
    factors.push_back(k);
    left /= k;
  }
  return factors;
}

CompositeChoice resolved_composite(const CompositeChoice& choice, int ranks) {
  CompositeChoice c = choice;
  if (c.scheme == CompositeScheme::RadixK && c.factors.empty()) c.factors = radix_k_factors(ranks);
  return c;
}

void check_composite_choice(const CompositeChoice& choice, int ranks) {
  if (choice.scheme != CompositeScheme::RadixK || choice.factors.empty()) return;
  long long product = 1;
  for (int k : choice.factors) {
    product *= k;
    if (product > ranks) break;
  }
  if (product != ranks) {
    throw UserError(
        "--composite " + to_string(choice) + ": the factors multiply to " +
        (product > ranks ? "more than " + std::to_string(ranks) : std::to_string(product)) +
        " but there are " + std::to_string(ranks) + " ranks: give factors >= 2 whose product is " +
        std::to_string(ranks) + ", or radix-k alone");
  }
}

int swap_round_count(const CompositeChoice& choice, int ranks) {
  if (choice.scheme == CompositeScheme::Direct) return 0;
  return static_cast<int>(detail::swap_schedule(choice, ranks).size());
}

Rect swap_part(const Rect& screen, const CompositeChoice& choice, int ranks, int position) {
  DELTACAST_CHECK(position >= 0 && position < ranks);
  return detail::final_parts(screen, detail::swap_schedule(choice, ranks),
                             ranks)[static_cast<std::size_t>(position)];
}

}  // namespace deltacast
