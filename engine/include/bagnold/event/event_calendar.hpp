#pragma once
// The event calendar of the event-driven engine: one entry per particle (its earliest predicted
// event) in an indexed binary min-heap, so the next event is found in O(1) and any particle's
// entry is replaced in O(log N).
//
// Invalidation is local and lazy, by per-particle event counters. A particle's counter moves on
// whenever its velocity changes course (a collision). A predicted collision stores the partner's
// counter as it was at prediction; if the partner's counter has moved on when the entry comes
// due, the entry is stale and only its owner is re-predicted. Nothing is lost by that: the
// owner's own course is unchanged, and every event of the owner with a particle that changed
// course was predicted by that particle when it changed (it predicts against all its
// neighbours). One entry per particle is enough because the globally first event is the
// earliest event of both its participants (Lubachevsky 1991, J. Comput. Phys. 94, 255, keeps
// the same one-event-per-sphere calendar).
//
// A cell crossing is the particle's own event: it never goes stale (the entry is replaced
// whenever the owner is re-predicted), so it carries no counter.
#include <cstdint>
#include <limits>
#include <vector>

namespace bagnold::event {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

/// The earliest events predicted for one particle. Times are absolute (engine time).
struct ParticleEvents {
  double collision_time = kNever;
  double crossing_time = kNever;
  std::int32_t partner = -1;          ///< slot of the collision partner
  std::uint32_t partner_count = 0;    ///< the partner's event counter at prediction
  std::int8_t crossing_axis = 0;      ///< 0, 1, 2: which cell face is crossed next
  std::int8_t crossing_dir = 0;       ///< +1 or -1
};

class EventCalendar {
 public:
  void reset(std::size_t n) {
    events_.assign(n, ParticleEvents{});
    count_.assign(n, 0);
    key_.assign(n, kNever);
    heap_.resize(n);
    pos_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      heap_[k] = static_cast<std::int32_t>(k);
      pos_[k] = static_cast<std::int32_t>(k);
    }
  }

  std::size_t size() const { return heap_.size(); }
  /// The particle whose entry is due first, and that entry's time.
  std::size_t top() const { return static_cast<std::size_t>(heap_[0]); }
  double top_time() const { return heap_.empty() ? kNever : key_[heap_[0]]; }

  ParticleEvents& events(std::size_t i) { return events_[i]; }
  const ParticleEvents& events(std::size_t i) const { return events_[i]; }

  std::uint32_t count(std::size_t i) const { return count_[i]; }
  /// The particle changed course: every entry predicted against it is stale from now on.
  void bump(std::size_t i) { ++count_[i]; }

  /// Whether i's collision entry still describes two unchanged courses.
  bool collision_valid(std::size_t i) const {
    const ParticleEvents& e = events_[i];
    return e.partner >= 0 && count_[static_cast<std::size_t>(e.partner)] == e.partner_count;
  }

  /// Keep a candidate collision if it is earlier than the one held (the caller re-keys).
  void offer_collision(std::size_t i, double t, std::size_t partner) {
    ParticleEvents& e = events_[i];
    if (t < e.collision_time) {
      e.collision_time = t;
      e.partner = static_cast<std::int32_t>(partner);
      e.partner_count = count_[partner];
    }
  }
  void clear_collision(std::size_t i) {
    events_[i].collision_time = kNever;
    events_[i].partner = -1;
  }
  void set_crossing(std::size_t i, double t, int axis, int dir) {
    events_[i].crossing_time = t;
    events_[i].crossing_axis = static_cast<std::int8_t>(axis);
    events_[i].crossing_dir = static_cast<std::int8_t>(dir);
  }

  /// Re-key i's heap entry after its events changed.
  void update(std::size_t i) {
    const ParticleEvents& e = events_[i];
    const double t = e.collision_time < e.crossing_time ? e.collision_time : e.crossing_time;
    const double old = key_[i];
    key_[i] = t;
    if (t < old) {
      sift_up(pos_[i]);
    } else if (t > old) {
      sift_down(pos_[i]);
    }
  }

 private:
  void place(std::int32_t k, std::int32_t i) {
    heap_[k] = i;
    pos_[i] = k;
  }
  void sift_up(std::int32_t k) {
    const std::int32_t i = heap_[k];
    const double t = key_[i];
    while (k > 0) {
      const std::int32_t parent = (k - 1) / 2;
      if (!(t < key_[heap_[parent]])) break;
      place(k, heap_[parent]);
      k = parent;
    }
    place(k, i);
  }
  void sift_down(std::int32_t k) {
    const std::int32_t n = static_cast<std::int32_t>(heap_.size());
    const std::int32_t i = heap_[k];
    const double t = key_[i];
    while (true) {
      std::int32_t child = 2 * k + 1;
      if (child >= n) break;
      if (child + 1 < n && key_[heap_[child + 1]] < key_[heap_[child]]) ++child;
      if (!(key_[heap_[child]] < t)) break;
      place(k, heap_[child]);
      k = child;
    }
    place(k, i);
  }

  std::vector<ParticleEvents> events_;
  std::vector<std::uint32_t> count_;
  std::vector<double> key_;
  std::vector<std::int32_t> heap_;  ///< heap position -> particle
  std::vector<std::int32_t> pos_;   ///< particle -> heap position
};

}  // namespace bagnold::event
