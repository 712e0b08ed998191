#pragma once
// What the history-keeping contact laws remember per contact (ContactMemory: the tangential and
// rolling springs' stretch), for as long as the contact lasts.
//
// The memory sits in slots aligned with a list of candidate contacts (the Verlet list's pairs, or
// the grains near each wall), so that between two rebuilds a step reads and writes slot p of
// listed contact p and does no lookup at all. When the list changes (a rebuild, the grains'
// reordering, or every step with a pair finder that keeps no list) the slots are realigned by key:
// a contact is named by its grains' ids, which travel with the grains, not by their indices.
// A listed contact that does not touch has its slot zeroed: the memory is dropped when the
// contact opens. A checkpoint keeps the touching contacts by key, so a resumed run realigns to
// the same memory, bit for bit.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "contact/material_law.h"
#include "src/core/checkpoint.h"

namespace silo {

class ContactHistory {
 public:
  // A pair by its grains' ids, the smaller first; a wall contact by the grain's id and the wall.
  static std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
    return a < b ? std::uint64_t{a} << 32 | b : std::uint64_t{b} << 32 | a;
  }
  static std::uint64_t wall_key(std::uint32_t id, std::size_t wall) { return std::uint64_t{id} << 32 | static_cast<std::uint32_t>(wall); }

  // The list's version the slots are aligned with (-2: none yet).
  long version() const { return version_; }

  // Aligns the slots with a new list of keys: each takes the memory its key held, zero if none.
  void realign(std::vector<std::uint64_t>& keys, long version) {
    // What is held, by key (the zero slots are contacts that did not touch: nothing to keep).
    held_.clear();
    for (std::size_t s = 0; s < keys_.size(); ++s)
      if (!is_zero(memory_[s])) held_.push_back({keys_[s], memory_[s]});
    std::sort(held_.begin(), held_.end(), [](const Held& a, const Held& b) { return a.key < b.key; });
    keys_.swap(keys);
    memory_.assign(keys_.size(), ContactMemory{});
    if (!held_.empty())
      for (std::size_t s = 0; s < keys_.size(); ++s) {
        const auto it = std::lower_bound(held_.begin(), held_.end(), keys_[s], [](const Held& h, std::uint64_t k) { return h.key < k; });
        if (it != held_.end() && it->key == keys_[s]) memory_[s] = it->memory;
      }
    version_ = version;
  }

  ContactMemory* slots() { return memory_.data(); }
  std::size_t size() const { return memory_.size(); }
  // Contacts with a memory (touching, with a stretched spring).
  std::size_t held() const {
    return static_cast<std::size_t>(std::count_if(memory_.begin(), memory_.end(), [](const ContactMemory& m) { return !is_zero(m); }));
  }
  std::size_t memory_bytes() const {
    return keys_.capacity() * sizeof(std::uint64_t) + memory_.capacity() * sizeof(ContactMemory) + held_.capacity() * sizeof(Held);
  }

  void save(CheckpointWriter& w) const {
    std::vector<Held> out;
    for (std::size_t s = 0; s < keys_.size(); ++s)
      if (!is_zero(memory_[s])) out.push_back({keys_[s], memory_[s]});
    std::sort(out.begin(), out.end(), [](const Held& a, const Held& b) { return a.key < b.key; });
    w.u64(out.size());
    for (const Held& h : out) w.u64(h.key), w.f64(h.memory.slip.x), w.f64(h.memory.slip.y), w.f64(h.memory.roll.x), w.f64(h.memory.roll.y);
  }
  // The saved contacts, aligned with no list: the next force evaluation realigns them.
  void load(CheckpointReader& r) {
    const std::uint64_t count = r.u64();
    if (count > (std::uint64_t{1} << 40)) throw std::runtime_error("checkpoint: contact history of impossible length");
    keys_.resize(count), memory_.resize(count);
    for (std::size_t s = 0; s < count; ++s) {
      keys_[s] = r.u64();
      memory_[s].slip.x = r.f64(), memory_[s].slip.y = r.f64(), memory_[s].roll.x = r.f64(), memory_[s].roll.y = r.f64();
    }
    version_ = -2;
  }
  // The walls were renumbered: wall k is now to[k] (-1: gone, and its contacts' memory with it).
  void rename_walls(const std::vector<long>& to) {
    std::size_t kept = 0;
    for (std::size_t s = 0; s < keys_.size(); ++s) {
      const std::uint32_t wall = static_cast<std::uint32_t>(keys_[s]);
      if (wall >= to.size() || to[wall] < 0) continue;
      keys_[kept] = (keys_[s] >> 32) << 32 | static_cast<std::uint32_t>(to[wall]), memory_[kept++] = memory_[s];
    }
    keys_.resize(kept), memory_.resize(kept);
    version_ = -2;
  }
  void clear() { keys_.clear(), memory_.clear(), version_ = -2; }

 private:
  struct Held {
    std::uint64_t key;
    ContactMemory memory;
  };
  static bool is_zero(const ContactMemory& m) { return m.slip.x == 0 && m.slip.y == 0 && m.roll.x == 0 && m.roll.y == 0; }

  std::vector<std::uint64_t> keys_;
  std::vector<ContactMemory> memory_;
  std::vector<Held> held_;
  long version_ = -2;
};

}  // namespace silo
