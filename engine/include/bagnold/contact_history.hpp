#pragma once
// The per-contact state of a (Normal, Tangential) pair of laws, shared by the particle pair loop
// (contact_forces.hpp) and the wall pass (wall_forces.hpp): one struct of the two laws' History
// types, which costs nothing when both are empty.
//
// Lifetime rule (both loops): value-initialised when a contact opens, kept while it touches, and
// reset when it stops touching, so a re-contact starts fresh.
#include <cstddef>
#include <type_traits>

namespace bagnold {

/// Doubles a law's History holds (0 for an empty History; otherwise History::kDoubles).
template <class H>
constexpr std::size_t doubles_of() {
  if constexpr (std::is_empty_v<H>) {
    return 0;
  } else {
    return H::kDoubles;
  }
}

template <class Normal, class Tangential>
struct ContactHistory {
  using NormalHistory = typename Normal::History;
  using TangentialHistory = typename Tangential::History;
  static constexpr bool kAny = !std::is_empty_v<NormalHistory> || !std::is_empty_v<TangentialHistory>;

  [[no_unique_address]] NormalHistory normal{};
  [[no_unique_address]] TangentialHistory tangential{};

  // Flat form for checkpoints: the normal law's doubles, then the tangential law's.
  static constexpr std::size_t kDoubles = doubles_of<NormalHistory>() + doubles_of<TangentialHistory>();
  void save(double* out) const {
    if constexpr (doubles_of<NormalHistory>() > 0) normal.save(out);
    if constexpr (doubles_of<TangentialHistory>() > 0) tangential.save(out + doubles_of<NormalHistory>());
  }
  void load(const double* in) {
    if constexpr (doubles_of<NormalHistory>() > 0) normal.load(in);
    if constexpr (doubles_of<TangentialHistory>() > 0) tangential.load(in + doubles_of<NormalHistory>());
  }
  /// A contact that is not touching has exactly the value-initialised history.
  bool is_default() const {
    bool d = true;
    if constexpr (doubles_of<NormalHistory>() > 0) d = d && normal == NormalHistory{};
    if constexpr (doubles_of<TangentialHistory>() > 0) d = d && tangential == TangentialHistory{};
    return d;
  }
};

}  // namespace bagnold
