#pragma once
// The CEP stage's three event types (paper Table 2), with the property names the paper's EPL queries use,
// and the one record the ingest queue carries.
//
// Names are interned (names.hpp): events carry integer name ids, never strings. Coordinates are cells of
// the flying zone. `time` is the event's own time property (ms, as the paper's POJOs carry it); the stage's
// window semantics use the arrival tick instead (DESIGN.md "EPL semantics"), which every event has, whether
// or not its type carries a time property.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace swarmgrid::cep {

using NameId = std::uint32_t;
using Tick = std::uint32_t;

struct DroneLocEvent {
  NameId droneName = 0;
  std::int32_t x = 0, y = 0, z = 0;
  std::int64_t time = 0;
};

struct SObsEvent {
  NameId obstacleName = 0;
  std::int32_t x = 0, y = 0, z = 0;
};

struct MObsEvent {
  NameId obstacleName = 0;
  std::int32_t x = 0, y = 0, z = 0;
  std::int64_t time = 0;
};

enum class StreamType : std::uint8_t { DroneLocEvent = 0, SObsEvent = 1, MObsEvent = 2 };
inline constexpr std::size_t kStreamTypes = 3;

std::string_view stream_name(StreamType s) noexcept;
std::optional<StreamType> stream_from_name(std::string_view name) noexcept;

// The queue record: any of the three, tagged, with the tick at which it was produced (its arrival tick).
// 32 bytes, trivially copyable, so that the queue moves it by memcpy.
struct Event {
  StreamType type = StreamType::DroneLocEvent;
  Tick tick = 0;
  NameId name = 0;  // droneName or obstacleName
  std::int32_t x = 0, y = 0, z = 0;
  std::int64_t time = 0;  // 0 for SObsEvent, which has no time property

  static Event of(const DroneLocEvent& e, Tick t) noexcept {
    return {StreamType::DroneLocEvent, t, e.droneName, e.x, e.y, e.z, e.time};
  }
  static Event of(const SObsEvent& e, Tick t) noexcept { return {StreamType::SObsEvent, t, e.obstacleName, e.x, e.y, e.z, 0}; }
  static Event of(const MObsEvent& e, Tick t) noexcept {
    return {StreamType::MObsEvent, t, e.obstacleName, e.x, e.y, e.z, e.time};
  }
};
static_assert(sizeof(Event) == 32);

// Properties of the three event types, as the EPL text names them.
enum class Property : std::uint8_t { name, x, y, z, time };
enum class ValueType : std::uint8_t { integer, name, boolean };

struct PropertyInfo {
  Property property;
  ValueType type;
};

// The property `text` of stream `s` (droneName for DroneLocEvent, obstacleName for the others; x, y, z;
// time except on SObsEvent), or nothing if the stream has no such property.
std::optional<PropertyInfo> find_property(StreamType s, std::string_view text) noexcept;

inline std::int64_t property_value(const Event& e, Property p) noexcept {
  switch (p) {
    case Property::name: return e.name;
    case Property::x: return e.x;
    case Property::y: return e.y;
    case Property::z: return e.z;
    case Property::time: return e.time;
  }
  return 0;
}

}  // namespace swarmgrid::cep
