#include "swarmgrid/cep/events.hpp"

#include <stdexcept>

#include "swarmgrid/cep/names.hpp"

namespace swarmgrid::cep {

std::string_view stream_name(StreamType s) noexcept {
  switch (s) {
    case StreamType::DroneLocEvent: return "DroneLocEvent";
    case StreamType::SObsEvent: return "SObsEvent";
    case StreamType::MObsEvent: return "MObsEvent";
  }
  return "?";
}

std::optional<StreamType> stream_from_name(std::string_view name) noexcept {
  if (name == "DroneLocEvent") return StreamType::DroneLocEvent;
  if (name == "SObsEvent") return StreamType::SObsEvent;
  if (name == "MObsEvent") return StreamType::MObsEvent;
  return std::nullopt;
}

std::optional<PropertyInfo> find_property(StreamType s, std::string_view text) noexcept {
  if (text == "x") return PropertyInfo{Property::x, ValueType::integer};
  if (text == "y") return PropertyInfo{Property::y, ValueType::integer};
  if (text == "z") return PropertyInfo{Property::z, ValueType::integer};
  if (s == StreamType::DroneLocEvent && text == "droneName") return PropertyInfo{Property::name, ValueType::name};
  if (s != StreamType::DroneLocEvent && text == "obstacleName") return PropertyInfo{Property::name, ValueType::name};
  if (s != StreamType::SObsEvent && text == "time") return PropertyInfo{Property::time, ValueType::integer};
  return std::nullopt;
}

NameId NameTable::intern(std::string_view name) {
  std::lock_guard lock(mutex_);
  auto [it, inserted] = ids_.try_emplace(std::string(name), static_cast<NameId>(names_.size()));
  if (inserted) names_.emplace_back(name);
  return it->second;
}

std::optional<NameId> NameTable::find(std::string_view name) const {
  std::lock_guard lock(mutex_);
  if (auto it = ids_.find(std::string(name)); it != ids_.end()) return it->second;
  return std::nullopt;
}

std::string NameTable::name_of(NameId id) const {
  std::lock_guard lock(mutex_);
  if (id >= names_.size()) throw std::out_of_range("name id " + std::to_string(id) + " was never interned");
  return names_[id];
}

std::size_t NameTable::size() const {
  std::lock_guard lock(mutex_);
  return names_.size();
}

}  // namespace swarmgrid::cep
