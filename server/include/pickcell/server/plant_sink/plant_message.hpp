#pragma once
// One MQTT message from a cell, turned into the row it becomes, or into the
// reason it cannot be stored. Pure: no broker, no database.

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "pickcell/server/plant_sink/oee_document.hpp"

namespace pickcell::plant {

/// The cell a topic names: pickcell/<site>/<area>/<line>/<cell>/...
struct CellPath {
  std::string site, area, line, cell;
  std::string path() const { return site + "/" + area + "/" + line + "/" + cell; }
};

/// A trial record, as the plant table's columns. The cell and the trial id
/// come from the topic, never from the payload.
struct TrialRow {
  CellPath cell;
  std::int64_t trial_id = 0;
  std::string started_utc;  ///< ISO-8601 UTC, the partition key
  std::optional<std::string> ended_utc;
  std::string recipe, kind, strategy, product, state;
  std::optional<int> recipe_version;
  std::optional<std::string> outcome;  ///< S, FL, FM, FML; none for an aborted trial
  std::string reason;
  std::optional<double> duration_s;
  std::optional<int> attempts, jumps;
  std::string record_json;  ///< the whole payload as it came, for the JSONB column
};

/// A cell's retained oee or state message, kept as it came (its shape is the
/// publisher's); an oee document also checked, for its periods and its time.
struct CellDocument {
  CellPath cell;
  std::string topic_kind;          ///< "oee" or "state"
  std::string document_json;       ///< JSON (a bare state word becomes a JSON string)
  std::optional<OeeDocument> oee;  ///< an oee document's periods (always there for "oee")
};

/// Why a message was dropped: a short code for the metric label and the dead
/// letter, and the words for the log.
struct BadMessage {
  std::string code;  ///< topic, json, field, time
  std::string detail;
};

using PlantMessage = std::variant<TrialRow, CellDocument, BadMessage>;

/// Parses `payload` received on `topic`. Never throws.
PlantMessage parse_plant_message(const std::string& topic, const std::string& payload);

/// The month partition a trial's start falls in: "2026-12" for
/// "2026-12-16T...". `started_utc` has been checked by parse_plant_message.
std::string start_month(const std::string& started_utc);

}  // namespace pickcell::plant
