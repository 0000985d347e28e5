// The cell: GET /cell, POST /cell/recipe, the PackML commands, and cycles.
//
// These are software commands. The hardware emergency stop is wired to the
// robot controller and the vacuum supply on its own circuit: nothing here can
// bypass it, and the server never resets a protective stop by itself (a reset
// after a protective stop only clears the alarm once the cell reports it clear).

#include "pickcell/core/errors.hpp"
#include "pickcell/server/api/api.hpp"
#include "pickcell/server/api/cell_snapshot.hpp"
#include "pickcell/server/http/problem.hpp"
#include "recipe_lookup.hpp"

namespace pickcell::server {

using json = nlohmann::json;

namespace {

constexpr long long kMaxTrialsPerCycle = 100000;

std::string recipe_reference(const json& body) {
  const auto it = body.find("recipe");
  if (it == body.end()) return "";
  if (it->is_number_integer() && it->get<long long>() > 0)
    return std::to_string(it->get<long long>());
  if (it->is_string() && !it->get<std::string>().empty()) return it->get<std::string>();
  throw ApiError(http::status::bad_request, "\"recipe\" must be a recipe id or name", "/recipe");
}

json cycle_json(const db::CycleInfo& c) {
  return {{"id", c.id},
          {"recipe", {{"id", c.recipe_id}, {"name", c.recipe}, {"version", c.recipe_version}}},
          {"requested_trials", c.requested_trials},
          {"started_utc", c.started_utc},
          {"ended_utc", c.ended_utc.empty() ? json() : json(c.ended_utc)},
          {"end_reason", c.end_reason.empty() ? json() : json(c.end_reason)},
          {"end_detail", c.end_detail.empty() ? json() : json(c.end_detail)},
          {"trials", {{"completed", c.completed}, {"running", c.running}, {"aborted", c.aborted}}},
          {"outcomes", {{"S", c.s}, {"FL", c.fl}, {"FM", c.fm}, {"FML", c.fml}}}};
}

}  // namespace

void add_cell_routes(Router& router, ApiServices& s) {
  const std::string base = kApiBase;
  router.add({http::verb::get, base + "/cell", Right::kRead, [&s](RequestContext& c) {
                return json_response(http::status::ok, cell_snapshot(s.cell.view()), c.request);
              }});
  router.add({http::verb::post, base + "/cell/recipe", Right::kRunCycles, [&s](RequestContext& c) {
                const json body = json_body(c);
                const std::string ref = recipe_reference(body);
                if (ref.empty())
                  throw ApiError(http::status::bad_request, "\"recipe\" is required", "/recipe");
                const db::StoredRecipe recipe = find_recipe(s.store, ref);
                c.audit_target = recipe.recipe.name;
                s.cell.select_recipe(recipe.id, recipe.version, recipe.recipe);
                return json_response(http::status::ok, cell_snapshot(s.cell.view()), c.request);
              }});
  const std::pair<const char*, PackmlCommand> commands[] = {
      {"hold", PackmlCommand::kHold},   {"resume", PackmlCommand::kResume},
      {"stop", PackmlCommand::kStop},   {"abort", PackmlCommand::kAbort},
      {"reset", PackmlCommand::kReset},
  };
  for (const auto& [name, command] : commands) {
    const Right right = command == PackmlCommand::kAbort || command == PackmlCommand::kReset
                            ? Right::kRecover
                            : Right::kRunCycles;
    router.add({http::verb::post, base + "/cell/" + name, right,
                [&s, command = command](RequestContext& c) {
                  s.cell.command(command);
                  return json_response(http::status::ok, cell_snapshot(s.cell.view()), c.request);
                }});
  }
  router.add(
      {http::verb::post, base + "/cycles", Right::kRunCycles, [&s](RequestContext& c) {
         const json body = json_body(c);
         const long long trials = integer_field(body, "trials", 1, kMaxTrialsPerCycle);
         std::string ref = recipe_reference(body);
         if (ref.empty()) {
           const auto selected = s.cell.view().recipe;
           if (!selected) {
             throw ApiError(http::status::bad_request,
                            "name a recipe, or select one first (POST /cell/recipe)", "/recipe");
           }
           ref = std::to_string(selected->id);
         }
         const db::StoredRecipe recipe = find_recipe(s.store, ref);
         const std::int64_t id =
             s.cell.start_cycle(recipe.id, recipe.version, recipe.recipe, static_cast<int>(trials));
         c.audit_target = "cycle " + std::to_string(id) + " of " + recipe.recipe.name;
         const std::string location = std::string(kApiBase) + "/cycles/" + std::to_string(id);
         return created(
             http::status::accepted,
             {{"id", id},
              {"recipe",
               {{"id", recipe.id}, {"name", recipe.recipe.name}, {"version", recipe.version}}},
              {"trials", trials},
              {"location", location}},
             c.request, location);
       }});
  router.add({http::verb::get, base + "/cycles/{id}", Right::kRead, [&s](RequestContext& c) {
                const std::int64_t id = id_param(c.param("id"), "a cycle id");
                const auto cycle = s.store.with([&](db::TrialStore& st) { return st.cycle(id); });
                if (!cycle) throw NotFound("no cycle " + std::to_string(id));
                json out = cycle_json(*cycle);
                if (const auto live = s.cell.cycle_progress(id)) out["live"] = *live;
                return json_response(http::status::ok, out, c.request);
              }});
}

}  // namespace pickcell::server
