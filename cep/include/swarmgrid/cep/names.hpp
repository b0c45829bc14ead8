#pragma once
// Interned names: drone and obstacle names are registered once and carried as integers by events.
//
// Thread safety: intern() and find() may be called concurrently (a mutex guards the table; interning is
// a registration-time operation, never on an event's path). name_of() returns a copy for the same reason.

#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::cep {

class NameTable {
 public:
  // The id of `name`, registering it if new. Ids are dense: 0, 1, 2, ... in registration order.
  NameId intern(std::string_view name);
  std::optional<NameId> find(std::string_view name) const;
  // Throws std::out_of_range for an id never handed out.
  std::string name_of(NameId id) const;
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::string, NameId> ids_;  // guarded by mutex_
  std::vector<std::string> names_;               // guarded by mutex_
};

}  // namespace swarmgrid::cep
